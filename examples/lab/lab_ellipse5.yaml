# An ellipse for five robots in an L-shaped motion-capture room (docs/flying.md):
# alpha1 = (x/2)^2 + (y/1.3)^2 - 1, alpha2 = z - (1.4 + 0.1 x): Gamma is a
# 2.0 x 1.3 m ellipse tilted from z = 1.2 m (west) to 1.6 m (east). The room
# is 5.2 x 5.1 m minus its north-east quarter (a polygon fence, floor 0.2 m,
# ceiling 2.4 m, margin 0.3 m). Five robots with the paper's radii stand on
# pads along the south wall (y = -2.1 m), take off to 1.0 m and fly one at a time to
# starts on the ellipse shrunk by 0.86 at z = 1.4 m.
name: lab_ellipse5
curve:
  alpha1: "(x/2)^2 + (y/1.3)^2 - 1"
  phi: "1.4 + 0.1*x"
  sigma: 1
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [1.643, 0.33, 1.4]}
    - {id: 1, position: [0.024, 1.118, 1.4]}
    - {id: 2, position: [-1.628, 0.361, 1.4]}
    - {id: 3, position: [-1.031, -0.895, 1.4]}
    - {id: 4, position: [0.991, -0.914, 1.4]}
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
  clearance: 0.1
  pads: [[2.0, -2.1], [0.0, -2.1], [-2.0, -2.1], [-1.0, -2.1], [1.0, -2.1]]
  geofence:
    polygon: [[-2.6, -2.5], [2.6, -2.5], [2.6, 1.8], [0.3, 1.8], [0.3, 2.6], [-2.6, 2.6]]
    floor: 0.2
    ceiling: 2.4
    margin: 0.3
    lookahead: 0.5
  failsafe: {pose_timeout: 0.25, neighbour_timeout: 1.0, hover_time: 2.0, stop_hover_time: 1.0}
