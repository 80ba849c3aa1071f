# fleet_spacing4.yaml flown by quadrotors (the Sec. 5.2 pipeline: 1 kHz physics,
# 150 Hz motion capture, 50 Hz control): in `perimeter launch` the world flies the
# bodies and each agent spaces its robot from its motion-capture pose.
name: fleet_spacing4_quad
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
  model: quadrotor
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
