name: session15_team
curve: {preset: paper, scale: 595.6216923467495}
team: {augmented_radius: 0.61, epsilon: 0.1, generate: {layout: cloud, count: 10000, radius: 1.0, min_separation: 0.61, seed: 5}}
control: {v_max: 0.2}
simulation: {duration: 60.0}
