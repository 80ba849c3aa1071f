# Holds: a circle of radius 2 at z = 1 and a team point-symmetric under a
# half turn (robots k and k + 2 mirrored through the axis), with Def. 6's
# tie band (control.priority_tolerance, 0.05 m): within it the lower id has
# priority, so check examines such pairs in both orders (assumption3.ties).
name: ties
curve: {alpha1: "x^2 + y^2 - 4", phi: "1"}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [3.5, 0, 2]}
    - {id: 1, position: [0, 3.5, 2]}
    - {id: 2, position: [-3.5, 0, 2]}
    - {id: 3, position: [0, -3.5, 2]}
control: {v_max: 0.2, priority_tolerance: 0.05}
simulation: {dt: 0.02, duration: 90}
