# The default six-robot team (README) with a short duration, for the fleet
# runtime tests: the paper's curve, r = 0.3, r~ = 0.6, R = 1.4, v_max = 0.2.
name: fleet6
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 6, radius: 2.2, center: [0, 0, -1.0], phase: 0.3}
control:
  v_max: 0.2
  saturation: clip
simulation:
  model: kinematic
  dt: 0.02
  duration: 50
  seed: 1
