# Even spacing over DDS (docs/spacing.md, "Fleet runtime"): four robots on
# the paper's curve (L = 10.24 m), started on Gamma with uneven gaps of
# 0.2, 0.25, 0.25 and 0.3 L; the spacing law evens them out to L / 4.
name: fleet_spacing4
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate:
    - {layout: on_curve, count: 1, phase: 0.0}
    - {layout: on_curve, count: 1, phase: 0.2}
    - {layout: on_curve, count: 1, phase: 0.45}
    - {layout: on_curve, count: 1, phase: 0.7}
control:
  v_max: 0.2
  saturation: clip
simulation:
  model: kinematic
  dt: 0.02
  duration: 60
  seed: 1
spacing:
  enabled: true
  nominal_speed: 0.12
  gain: 1.0
  min_speed: 0.04
  max_speed: 0.2
  ring_timeout: 1.0
surveillance:
  from: 30
