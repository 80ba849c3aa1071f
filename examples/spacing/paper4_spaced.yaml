# Even spacing (docs/spacing.md, an addition beyond the paper): four robots
# from uneven starts on the paper's curve, each setting its speed along Gamma
# from its arc-length phase and its ring neighbours'. Compare the "spacing"
# and "idle time" lines of `perimeter run` with and without the section.
name: paper4_spaced
curve: {preset: paper}
team:
  augmented_radius: 0.61
  robots:
    - {id: 0, position: [2.2, 0.0, -1.0]}
    - {id: 1, position: [1.685, 1.414, -1.0]}
    - {id: 2, position: [0.382, 2.167, -1.0]}
    - {id: 3, position: [-2.2, 0.0, -1.0]}
spacing: {enabled: true}
simulation: {duration: 150}
