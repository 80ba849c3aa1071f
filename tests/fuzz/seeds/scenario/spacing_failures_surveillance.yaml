# A scenario with the even-spacing law (docs/spacing.md), two failures and a
# surveillance section (docs/surveillance.md), every value given.
name: seed_spacing
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 4, radius: 2.2, center: [0, 0, -1.0], phase: 0.3}
control:
  v_max: 0.2
  saturation: clip
simulation:
  model: kinematic
  dt: 0.02
  duration: 0.2
  seed: 1
spacing:
  enabled: true
  nominal_speed: 0.15
  gain: 0.5
  min_speed: 0.05
  max_speed: 0.2
  ring_timeout: 1.0
  box: [-3, 3, -3, 3]
failures:
  - {id: 1, at: 0.1}
  - {id: 3, at: 0.12, mode: leave}
surveillance:
  bins: 50
  watch_distance: 0.5
  from: 0.05
