# Fig. 6, 6 robots, with R = 1.4 m (the Fig. 8 value), flown as quadrotors
# through the Sec. 5.2 pipeline (same team and starts as fig6_6_r14.yaml).
# The paper's curve (Sec. 5.3): alpha1 = 0.3x^4 - 0.03x^2y^2 + 0.3y^4 - 1,
# alpha2 = z + 0.5(x^2 + y^2) + 1, so Gamma lies at z in about [-2.3, -1.9].
# r = 0.3 m, r~ = 0.6 m, eps = 0.1 m, v_max = 0.2 m/s, control at 50 Hz.
# Initial positions (the paper gives none): evenly spaced on a circle of
# radius 2.2 m at z = -1.0 m, starting at angle 0.3 rad, outside the cylinder
# alpha1 = 0 and above the paraboloid alpha2 = 0, inside the region B of
# Assumption 1 (|alpha1| < 7, |alpha2| < 3.5), pairwise separations > 2r~ + eps.
# R = 1.4 > 2r~ + eps = 1.3: the modulation is continuous, as Sec. 3 needs.
name: fig6_6_quadrotor
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [2.102, 0.65, -1.0]}
    - {id: 1, position: [0.488, 2.145, -1.0]}
    - {id: 2, position: [-1.614, 1.495, -1.0]}
    - {id: 3, position: [-2.102, -0.65, -1.0]}
    - {id: 4, position: [-0.488, -2.145, -1.0]}
    - {id: 5, position: [1.614, -1.495, -1.0]}
control:
  v_max: 0.2
  saturation: clip
simulation:
  model: quadrotor
  duration: 60
  seed: 1
vehicle:
  preset: hummingbird
# Defaults of the pipeline, written out: 1 kHz physics and on-board SE(3),
# 150 Hz motion capture with 1 mm noise, 50 Hz control and radio.
pipeline:
  physics_rate: 1000
  mocap_rate: 150
  mocap_noise: 0.001
  control_rate: 50
  radio_rate: 50
