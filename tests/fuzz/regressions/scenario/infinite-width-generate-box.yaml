curve: {preset: paper}
team:
  augmented_radius: 0.61
  generate: {layout: on_curve, count: 3, box: [-1e308, 1e308, -3, 3]}
