# Fig. 8 (Sec. 5.3): six quadrotors through the Sec. 5.2 pipeline.
# The paper's curve: alpha1 = 0.3x^4 - 0.03x^2y^2 + 0.3y^4 - 1,
# alpha2 = z + 0.5(x^2 + y^2) + 1 (Gamma at z in about [-2.3, -1.9]).
# r = 0.3 m, r~ = 0.6 m, eps = 0.1 m, R = 1.4 m, v_max = 0.2 m/s.
# Initial positions (the paper gives none): a ring of radius 1.38 m at
# z = -1.0 m from angle 0.3 rad, so that neighbours start 1.38 m apart:
# inside each other's sensing range (R = 1.4) but beyond 2 r~ + eps = 1.3
# (Assumption 1(i)). Every vehicle starts hovering there.
# Pipeline (defaults written out): physics and on-board SE(3) at 1 kHz,
# motion capture at 150 Hz with 1 mm noise, velocities by finite
# differences low-passed with 0.02 s, controller and eq. (8) at 50 Hz with
# |qddot_d| capped at 1 m/s^2 (see PipelineConfig), radio at 50 Hz.
name: fig8_quadrotor
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [1.3184, 0.4078, -1.0]}
    - {id: 1, position: [0.306, 1.3456, -1.0]}
    - {id: 2, position: [-1.0124, 0.9378, -1.0]}
    - {id: 3, position: [-1.3184, -0.4078, -1.0]}
    - {id: 4, position: [-0.306, -1.3456, -1.0]}
    - {id: 5, position: [1.0124, -0.9378, -1.0]}
control:
  v_max: 0.2
  saturation: clip
simulation:
  model: quadrotor
  duration: 60
  seed: 1
vehicle:
  preset: hummingbird
pipeline:
  physics_rate: 1000
  mocap_rate: 150
  mocap_noise: 0.001
  mocap_latency: 0
  control_rate: 50
  radio_rate: 50
  radio_latency: 0
  radio_loss: 0
  acceleration_limit: 1.0
  velocity_filter: 0.02
