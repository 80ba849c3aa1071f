curve: {preset: paper}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [0, 0, -1e7]}
    - {id: 1, position: [2.2, 0, -1]}
simulation: {dt: 0.02, duration: 0.1}
