# Breaks Assumption 2: a Gaussian dip of depth 6 at (3, 0) in
# alpha1 = x^2 + y^2 - 1 makes a local minimum of alpha1 with alpha1 > 0 near
# (2.9, 0) (the dip's slope, up to 6 * sqrt(2) / 0.5 * exp(-1/2) = 10.3,
# beats the bowl's 2x = 6): a local minimum of alpha1^2 off Gamma.
name: attracting
curve:
  alpha1: "x^2 + y^2 - 1 - 6*exp(-((x - 3)^2 + y^2)/0.25)"
  phi: "-1"
  sigma: 1
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 4, radius: 4.0, center: [0, 0, 0], phase: 0.3}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 60}
