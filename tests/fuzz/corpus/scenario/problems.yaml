name: problems
world:
  bounds: {min: [-4, -3], max: [4, 3]}
  walls:
    - {name: pillar, polygon: [[-1, -1], [1, -1], [1, 1], [-1, 1]]}
agents:
  - {id: a, start: [0, 0], goal: [9, 0]}
  - {id: a, start: [0.1, 0], goal: [9, 0], radius: -0.2}
  - {id: c, start: [.nan, 0], goal: [1e309, 0]}
colour: red
