curve: {alpha1: "x^2 + y^2 - 4", phi: "1", sigma: 1e-300}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [2.2, 0, -1]}
