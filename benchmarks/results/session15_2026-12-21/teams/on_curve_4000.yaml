name: session15_team
curve: {preset: paper, scale: 527.2716620774503}
team: {augmented_radius: 0.61, epsilon: 0.1, generate: {layout: on_curve, count: 4000, jitter: 0.0}}
control: {v_max: 0.2}
simulation: {duration: 150.0}
