curve: {preset: paper}
team:
  augmented_radius: 0.61
  robots:
    - {id: 0, position: [2.2, 0, -1]}
    - {id: 1, position: [-2.2, 0, -1]}
spacing: {enabled: true, box: [-1e308, 1e308, -3, 3]}
