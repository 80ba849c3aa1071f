# Breaks Assumption 1(i): robots 0 and 1 start 1.0 m apart (bodies do not
# overlap: 1.0 > r_0 + r_1 = 0.6), not more than 2r~ + eps = 1.3 m.
name: close_starts
curve: {preset: paper}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [2.2, 0.0, -1.0]}
    - {id: 1, position: [2.2, 1.0, -1.0]}
    - {id: 2, position: [-2.2, 0.0, -1.0]}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 60}
