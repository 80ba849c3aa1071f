name: session15_team
curve: {preset: paper, scale: 263.63583103872514}
team: {augmented_radius: 0.61, epsilon: 0.1, generate: {layout: on_curve, count: 2000, jitter: 0.0}}
control: {v_max: 0.2}
simulation: {duration: 300.0}
