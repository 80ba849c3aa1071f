# Breaks Assumption 3: a dog bone alpha1 = y^2 - g(x),
# g(x) = (16 - x^2)(0.0027 + 0.25 exp(-(x^2 - 9)^2 / 8)): two lobes
# (half-width up to 1.33 m near |x| = 3) joined by a straight channel
# |x| < 1.5 of half-width sqrt(g) ~ 0.21-0.22 m. Robots circulating on its two
# sides pass each other 0.43 m apart, less than r_i + r_j = 0.6 m.
name: channel
curve:
  alpha1: "y^2 - (16 - x^2)*(0.0027 + 0.25*exp(-(x^2 - 9)^2/8))"
  phi: "-1"
  sigma: 1
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [0.0, 1.0, -0.5]}
    - {id: 1, position: [3.0, -2.0, -0.5]}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 60}
