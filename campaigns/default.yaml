# The default campaign (docs/campaign.md): every curve family, every start
# kind, clip and normalize. `perimeter campaign campaigns/default.yaml -n 1000`
name: default
seed: 1
scenarios: 1000
families:
  - {kind: ellipse, a: [3, 6], b: [2, 4]}
  - {kind: paper, a: [0.25, 0.35], b: [0, 0.06], c: [0.25, 0.35], scale: [1, 1.6]}
  - {kind: cassini, c: [1.8, 2.6], waist: [0.2, 1.6]}
  - {kind: superellipse, a: [2.5, 5], b: [2.5, 5]}
  - {kind: star, R: [3, 5], amplitude: [0.05, 0.2], k: [3, 6]}
  - {kind: tilted, a: [3, 6], b: [2, 4], tilt_x: [-0.3, 0.3], tilt_y: [-0.3, 0.3]}
team:
  size_fraction: [0.2, 1.1]     # N = round(f * floor(L / (2 r~ + eps))), at least min_robots
  min_robots: 2
  max_robots: 30
  radius: [0.2, 0.35]
  augmented_factor: [1.0, 1.25] # r~ = factor * 2 r
  epsilon: [0.05, 0.15]
  sensing_factor: [1.05, 2.0]   # R = factor * (2 r~ + eps)
starts:
  - {kind: random, weight: 2, band: 0.15, z_band: 0.5}
  - {kind: ring, weight: 1, scale: [0.92, 1.08]}
  - {kind: mirrored, weight: 1, band: 0.15, z_band: 0.5}
control:
  v_max: [0.15, 0.4]
  saturation: [clip, normalize]
simulation:
  dt: [0.02, 0.04]
  duration: [120, 180]
check: {pairs: 500}
reproducers: {max_runs: 12}
