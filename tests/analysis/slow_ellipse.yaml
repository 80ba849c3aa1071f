# Holds with a caveat: a 15 x 10 m ellipse (semi-axes 7.5 and 5 m) at
# z = 1 with v_max = 1 m/s. On Gamma |t| = |grad alpha1| =
# 2 sqrt(x^2 / 7.5^4 + y^2 / 5^4): 2 / 7.5 = 0.267 m/s at (+-7.5, 0) up to
# 2 / 5 = 0.4 m/s at (0, +-5), all far below v_max: the team circulates at
# a third of v_max (parameters.circulation_speed warns).
name: slow_ellipse
curve: {alpha1: "x^2/56.25 + y^2/25 - 1", phi: "1"}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [8.5, 0, 2]}
    - {id: 1, position: [-8.5, 0, 2]}
    - {id: 2, position: [0, 6, 1.5]}
control: {v_max: 1.0}
simulation: {dt: 0.02, duration: 120}
