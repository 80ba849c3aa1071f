# A small, fast campaign (docs/campaign.md): small curves, small teams, short runs.
name: smoke
seed: 7
scenarios: 20
families:
  - {kind: ellipse, a: [2.5, 3.5], b: [1.8, 2.5]}
  - {kind: paper}
  - {kind: cassini, c: [1.6, 2.0], waist: [0.2, 1.0]}
  - {kind: superellipse, a: [2, 3], b: [2, 3]}
  - {kind: star, R: [2.5, 3.5], amplitude: [0.05, 0.15], k: [4, 4]}
  - {kind: tilted, a: [2.5, 3.5], b: [1.8, 2.5]}
team:
  size_fraction: [0.2, 1.0]
  max_robots: 8
  radius: [0.25, 0.3]
  augmented_factor: [1.0, 1.1]
  epsilon: 0.1
  sensing_factor: [1.1, 1.6]
starts:
  - {kind: random}
  - {kind: ring}
  - {kind: mirrored}
control:
  v_max: [0.2, 0.4]
  saturation: [clip, normalize]
simulation:
  dt: 0.04
  duration: [40, 60]
check: {pairs: 200}
reproducers: {max_runs: 4}
