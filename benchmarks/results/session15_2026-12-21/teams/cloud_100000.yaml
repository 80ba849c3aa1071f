name: session15_team
curve: {preset: paper, scale: 5956.216923467495}
team: {augmented_radius: 0.61, epsilon: 0.1, generate: {layout: cloud, count: 100000, radius: 1.0, min_separation: 0.61, seed: 5}}
control: {v_max: 0.2}
simulation: {duration: 6.0}
