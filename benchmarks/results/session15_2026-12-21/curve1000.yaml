name: numpy_on_curve_1000
curve: {preset: paper, scale: 131.8173}
team: {augmented_radius: 0.61, epsilon: 0.1, generate: {layout: on_curve, count: 1000, jitter: 0.0}}
control: {v_max: 0.2}
simulation: {duration: 200.0}
