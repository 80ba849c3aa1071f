curve: {alpha1: "x", phi: "1e154"}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [2.2, 0, -1]}
    - {id: 1, position: [-2.2, 0, -1]}
    - {id: 2, position: [0, 2.2, -1]}
