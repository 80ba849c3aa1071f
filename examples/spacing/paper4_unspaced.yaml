# examples/spacing/paper4_spaced.yaml without its spacing: section: the paper's
# controller alone, for comparison (README, "Even spacing").
name: paper4_unspaced
curve: {preset: paper}
team:
  augmented_radius: 0.61
  robots:
    - {id: 0, position: [2.2, 0.0, -1.0]}
    - {id: 1, position: [1.685, 1.414, -1.0]}
    - {id: 2, position: [0.382, 2.167, -1.0]}
    - {id: 3, position: [-2.2, 0.0, -1.0]}
simulation: {duration: 150}
