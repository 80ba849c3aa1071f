# 10^4 robots in a 1 m tube about the paper's curve scaled so that there is
# 0.61 m of curve per robot (about six neighbours within R each). Starts
# 0.61 m apart: closer than 2 r~ + eps (Assumption 1 warns), so emergency
# stops (Def. 4) and yielding (Def. 6) run everywhere.
name: swarm_1e4_cloud
curve: {preset: paper, scale: 595.6}
team:
  augmented_radius: 0.61
  epsilon: 0.1
  generate: {layout: cloud, count: 10000, radius: 1.0, min_separation: 0.61, seed: 3}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 20}
