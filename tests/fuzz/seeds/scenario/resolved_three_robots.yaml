# Resolved scenario of this run: defaults applied, generators expanded.
name: seed
curve:
  preset: paper
  a: 0.29999999999999999
  b: 0.029999999999999999
  c: 0.29999999999999999
  d: -0.5
  e: 1
team:
  augmented_radius: 0.59999999999999998
  epsilon: 0.10000000000000001
  defaults: {radius: 0.29999999999999999, sensing_radius: 1.3999999999999999}
  robots:
    - {id: 0, position: [2.2000000000000002, 0, -1], radius: 0.29999999999999999, sensing_radius: 1.3999999999999999}
    - {id: 3, position: [-2.2000000000000002, 0, -1], radius: 0.29999999999999999, sensing_radius: 1.3999999999999999}
    - {id: 7, position: [0, 2.2000000000000002, -1], radius: 0.29999999999999999, sensing_radius: 1.3999999999999999}
control:
  v_max: 0.20000000000000001
  saturation: clip
  priority_tolerance: 0
simulation:
  model: kinematic
  dt: 0.02
  duration: 0.20000000000000001
  seed: 1
  convergence_tolerance: 0.0001
