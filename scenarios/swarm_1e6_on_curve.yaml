# 10^6 robots evenly spaced (1.35 m: two neighbours within R = 1.4 m) on the
# paper's curve scaled by s = 10^6 * 1.35 / 10.2414 (its length at scale 1).
name: swarm_1e6_on_curve
curve: {preset: paper, scale: 131817}
team:
  augmented_radius: 0.61
  epsilon: 0.1
  generate: {layout: on_curve, count: 1000000}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 4}
