# Fails one check (a short neck): a Cassini oval (x^2+y^2)^2 - 2a^2(x^2-y^2)
# + a^4 - b^4 with a = 2, b^2 = a^2 + 0.04: a peanut whose neck at x = 0 is
# 0.4 m wide, less than r_i + r_j = 0.6 m. The arcs diverge on both sides
# of the neck, and of two robots 2r~ apart across it the one with priority
# moves away (Assumption 3's sampled pairs hold; compare channel.yaml), but
# two robots passing the neck together would be 0.4 m apart: check fails
# curve.self_distance (Gamma's branches closer than r_i + r_j).
name: neck
curve:
  alpha1: "((x^2 + y^2)^2 - 8*(x^2 - y^2) + 16 - 4.04^2)/16"
  phi: "-1"
  sigma: 1
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [3.5, 0.5, -0.5]}
    - {id: 1, position: [-3.5, -0.5, -0.5]}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 60}
