# Satisfies everything: an ellipse in a tilted plane, z = 0.2 x + 1.
name: ellipse_tilted
curve:
  alpha1: "x^2/9 + y^2/4 - 1"
  phi: "0.2*x + 1"
  sigma: 1
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 5, radius: 4.5, center: [0, 0, 2], phase: 0.1}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 60}
