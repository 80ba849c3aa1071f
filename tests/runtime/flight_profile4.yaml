# tests/runtime (runtime_profile_*): examples/lab/lab_paper4.yaml with the fence
# 0.26 m outside Gamma's widest x (|x| <= 1.76 m) and y max (walls at x = +-2.0,
# y = 2.0, margin 0.1): the team circulates inside it; a gust (world --gust)
# that pushes a robot outward makes it meet the fence (hold, then land).
name: flight_profile4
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
  duration: 60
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
    box: {min: [-2.0, -2.5, 0.2], max: [2.0, 2.0, 2.3]}
    margin: 0.1
    lookahead: 0.5
  failsafe:
    pose_timeout: 0.25
    neighbour_timeout: 1.0
    operator_timeout: 0
    hover_time: 2.0
    stop_hover_time: 1.0
