# The paper's curve (Sec. 5.3) lifted and scaled into a motion-capture room
# of 5 x 5 x 2.5 m (docs/flying.md): alpha1 = 0.3x^4 - 0.03x^2y^2 + 0.3y^4 - 1,
# alpha2 = z + 0.5(x^2 + y^2) + e with e = -2.2 (the paper's e = 1 puts it
# below z = 0), then `scale: 1.3` (curve::scale_curve: s Gamma at the
# original's speeds). Gamma then spans |x|, |y| <= 1.76 m at z from 1.13 to
# 1.68 m: inside the fence (2.0 m from the walls' margin, 0.5..2.0 m high).
# Four robots with the paper's radii (r = 0.3 m as a safety radius around a
# Crazyflie-size vehicle, r~ = 0.6, eps = 0.1, R = 1.4, v_max = 0.2 m/s).
# They stand on four pads along the south wall (y = -1.9 m), take off to
# 1.0 m, fly one at a time to their starts (a ring of radius 1.0 m at
# z = 1.3 m, inside the curve's cylinder) and then run the paper's controller.
name: seed_flight
curve:
  preset: paper
  e: -2.2
  scale: 1.3
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [1.0, 0.0, 1.3]}
    - {id: 1, position: [0.0, 1.0, 1.3]}
    - {id: 2, position: [-1.0, 0.0, 1.3]}
    - {id: 3, position: [0.0, -1.0, 1.3]}
control:
  v_max: 0.2
  saturation: clip
simulation:
  model: kinematic
  dt: 0.02
  duration: 0.2
  seed: 1
flight:
  ground: 0.0
  takeoff_height: 1.0
  takeoff_speed: 0.5
  land_speed: 0.4
  goto_speed: 0.8
  arrive_tolerance: 0.05
  clearance: 0.1
  goto: sequential
  pads: [[1.5, -1.9], [0.5, -1.9], [-0.5, -1.9], [-1.5, -1.9]]
  geofence:
    box: {min: [-2.5, -2.5, 0.2], max: [2.5, 2.5, 2.3]}
    margin: 0.3
    lookahead: 0.5
  failsafe:
    pose_timeout: 0.25
    neighbour_timeout: 1.0
    operator_timeout: 0
    hover_time: 2.0
    stop_hover_time: 1.0
