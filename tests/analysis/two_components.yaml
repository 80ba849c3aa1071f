# Breaks the curve form: alpha1 = (x^2 - 4)^2 + y^2 - 1 = 0 is two ovals,
# around x = -2 and x = +2 (x^2 in [3, 5] for |y| <= 1).
name: two_components
curve:
  alpha1: "(x^2 - 4)^2 + y^2 - 1"
  phi: "-1"
  sigma: 1
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 6, radius: 4.0, center: [0, 0, 0], phase: 0.3}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 60}
