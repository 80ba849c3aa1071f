name: numpy_cloud_1000
curve: {preset: paper, scale: 59.5621}
team: {augmented_radius: 0.61, epsilon: 0.1, generate: {layout: cloud, count: 1000, radius: 1.0, min_separation: 0.61, seed: 5}}
control: {v_max: 0.2}
simulation: {duration: 200.0}
