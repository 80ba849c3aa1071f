# A scenario with a sensing section (docs/sensing.md): noise, dropout,
# delay, detection rate and seed, as the resolved scenario.yaml writes them.
name: seed_sensing
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 4, radius: 2.2, center: [0, 0, -1.0], phase: 0.3}
control:
  v_max: 0.2
simulation:
  model: kinematic
  dt: 0.02
  duration: 0.2
  seed: 1
sensing:
  model: gaussian
  noise: 0.02
  dropout: 0.1
  delay: 0.04
  rate: 25
  seed: 3
