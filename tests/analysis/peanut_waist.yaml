# Issue 13's reproducer: a peanut ((x^2 + y^2)^2 - 8 (x^2 - y^2) - 0.5) / 20
# whose waist at x = 0 is 2 sqrt(sqrt(16.5) - 4) = 0.498 m wide, less than
# r_i + r_j = 0.6 m: two robots passing the waist together collide.
# `perimeter check` fails it (curve.self_distance); two mirrored robots,
# a tie of Def. 6 at every step until the id decides it.
name: peanut_waist
curve: {alpha1: "((x^2 + y^2)^2 - 8*(x^2 - y^2) - 0.5)/20", phi: "1"}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [3.5, 0, 2]}
    - {id: 1, position: [-3.5, 0, 2]}
simulation: {duration: 120}
