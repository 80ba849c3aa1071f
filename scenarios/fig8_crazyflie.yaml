# Fig. 8 (Sec. 5.3) flown by six Crazyflie 2.x through the Sec. 5.2 pipeline:
# the same curve, team and starts as fig8_quadrotor.yaml (the paper's
# curve, r = 0.3 m, r~ = 0.6 m, eps = 0.1 m, R = 1.4 m, v_max = 0.2 m/s; a
# ring of radius 1.38 m at z = -1.0 m, every vehicle hovering there).
# r = 0.3 m is a safety radius here: a Crazyflie spans about 0.13 m.
# Vehicle: the crazyflie preset (RotorPy's parameters: m = 0.03 kg,
# tau_m = 72 ms, f_max = 0.14375 N, plus layout) with eq. (9) gains
# retuned for this task by dynamics::design_gains() with
#   omega_q = 0.6 rad/s, zeta_q = 1.0, omega_R = 6 rad/s, zeta_R = 0.7
# (the preset's Se3GainDesign::crazyflie() has omega_q = 1.2): the 72 ms
# rotor lag caps the attitude loop (its poles sum to -1/tau_m = -13.9
# rad/s), and the 50 Hz decentralized controller closes a loop around the
# position loop; with omega_q = 1.2 the team oscillates (RMS velocity error
# 0.3 m/s, W stuck near 1 after 60 s), with omega_q <= 0.8 and zeta_q = 1
# it converges. Measured (seeds 1-3): W(20 s) = 0.008-0.016 (W(0) = 5.92),
# min distance 1.24-1.25 m over 60 s (>= 2 r = 0.6), max tilt 2.7 deg, no
# rotor saturation. W then stays at 0.01-0.02 (seed 1: 0.0085 at 40 s,
# 0.018 at 60 s): the slower vehicle never brings every V_i below the
# 1e-4 tolerance, so summary.json says converged: false; the team
# circulates (sum of speeds ~1.2 = N v_max). Gains: k_q = m omega_q^2, k_v = 2 zeta_q omega_q m,
# k_R = 2 J tau_m omega_R^2 p, k_Omega = J tau_m (omega_R^2 + 2 zeta_R omega_R p),
# p = 1/tau_m - 2 zeta_R omega_R, J = 1.43e-5 kg m^2 (README, "How the
# eq. (9) gains of a preset are tuned"). Pipeline: the defaults.
name: fig8_crazyflie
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
  preset: crazyflie
  k_q: 0.0108          # 0.03 * 0.6^2
  k_v: 0.036           # 2 * 1.0 * 0.6 * 0.03
  k_R: 4.0689792e-4    # 2 * 1.43e-5 * 0.072 * 6^2 * 5.48889
  k_Omega: 8.4537024e-5  # 1.43e-5 * 0.072 * (36 + 2 * 0.7 * 6 * 5.48889)
pipeline:
  physics_rate: 1000
  mocap_rate: 150
  mocap_noise: 0.001
  control_rate: 50
  radio_rate: 50
  acceleration_limit: 1.0
  velocity_filter: 0.02
