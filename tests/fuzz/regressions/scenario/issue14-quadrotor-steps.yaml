curve: {preset: paper}
team:
  augmented_radius: 0.6
  robots:
    - {id: 0, position: [2.2, 0, -1]}
simulation: {model: quadrotor, duration: 1e6}
pipeline: {physics_rate: 1e6, control_rate: 1e6, radio_rate: 1e6}
