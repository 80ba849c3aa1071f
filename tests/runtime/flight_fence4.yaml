# tests/runtime (runtime_flight_failsafe): examples/lab/lab_paper4.yaml with the fence's east
# wall at x = 1.9 m: Gamma reaches x = 1.76 > 1.9 - margin 0.3, so robots circulating
# there hit the geofence (hold, then land).
name: flight_fence4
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
    box: {min: [-2.5, -2.5, 0.2], max: [1.9, 2.5, 2.3]}
    margin: 0.3
    lookahead: 0.5
  failsafe:
    pose_timeout: 0.25
    neighbour_timeout: 1.0
    operator_timeout: 0
    hover_time: 2.0
    stop_hover_time: 1.0
