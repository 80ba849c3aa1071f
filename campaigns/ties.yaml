# Exact priority ties (issue 13): only half-turn-symmetric curves and
# symmetric starts (mirrored pairs; rings, which are nearly symmetric), with
# the three saturation modes. `perimeter campaign campaigns/ties.yaml`
name: ties
seed: 13
scenarios: 500
families:
  - {kind: ellipse, a: [3, 6], b: [2, 4]}
  - {kind: paper, a: [0.25, 0.35], b: [0, 0.06], c: [0.25, 0.35], scale: [1, 1.6]}
  - {kind: cassini, c: [1.8, 2.6], waist: [0.2, 1.6]}
  - {kind: superellipse, a: [2.5, 5], b: [2.5, 5]}
  - {kind: star, R: [3, 5], amplitude: [0.05, 0.2], k: [4, 4]}
team:
  size_fraction: [0.2, 0.9]
  max_robots: 30
  radius: [0.2, 0.35]
  augmented_factor: [1.0, 1.25]
  epsilon: [0.05, 0.15]
  sensing_factor: [1.05, 2.0]
starts:
  - {kind: mirrored, weight: 3, band: [0, 0.15], z_band: [0, 0.5]}
  - {kind: ring, weight: 1, scale: [0.95, 1.05]}
control:
  v_max: [0.15, 0.4]
  saturation: [clip, normalize, scaled]
simulation:
  dt: [0.02, 0.04]
  duration: [120, 180]
check: {pairs: 500}
