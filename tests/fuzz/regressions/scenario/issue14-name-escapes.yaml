name: "../../escaped/x"
curve: {preset: paper}
team:
  augmented_radius: 0.6
  robots:
    - {id: 0, position: [2.2, 0, -1]}
