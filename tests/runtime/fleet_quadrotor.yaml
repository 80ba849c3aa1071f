# The fleet runtime's six robots (fleet_scenario.yaml) as quadrotors: the
# world flies each through eq. (8), the on-board SE(3) controller at 1 kHz
# and the rigid body (Sec. 5.1-5.2), motion capture at 150 Hz with 1 mm
# noise; the agents are unchanged. For tests/runtime/runtime_test.sh (quadrotor).
name: fleet6_quadrotor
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
  model: quadrotor
  duration: 90  # 50 s converge unloaded; the margin covers scheduling stalls of a loaded machine (--speed 5; 70 s once fell short under the full suite)
  seed: 1
vehicle:
  preset: hummingbird
pipeline:
  physics_rate: 1000
  mocap_rate: 150
  mocap_noise: 0.001
  control_rate: 50
