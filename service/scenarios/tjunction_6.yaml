name: tjunction_6
description: >
  A T-junction of 1.1 m corridors: the main corridor runs east-west (y in [-0.55, 0.55],
  x from -5 to 5), the stem goes south from its middle (x in [-0.55, 0.55], down to
  y = -5). Agents come from both ends of the main corridor and up the stem, and cross:
  two turn into the stem, two come out of it round its corners, two go straight through.
world:
  bounds: {min: [-5, -5], max: [5, 1]}
  walls:
    - {name: north, polygon: [[-5, 0.55], [5, 0.55], [5, 1], [-5, 1]]}
    - {name: southwest, polygon: [[-5, -5], [-0.55, -5], [-0.55, -0.55], [-5, -0.55]]}
    - {name: southeast, polygon: [[0.55, -5], [5, -5], [5, -0.55], [0.55, -0.55]]}
agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}
agents:
  - {id: w1, start: [-4.5, 0.2], goal: [4.5, 0.2]}
  - {id: w2, start: [-3.7, -0.2], goal: [-0.2, -4.5]}
  - {id: e1, start: [4.5, -0.2], goal: [-4.5, -0.2]}
  - {id: e2, start: [3.7, 0.2], goal: [0.2, -4.5]}
  - {id: s1, start: [0.0, -4.5], goal: [-4.5, 0.2]}
  - {id: s2, start: [0.0, -3.7], goal: [4.5, -0.2]}
controller:
  dt: 0.05
  barrier_gain: 1.0
  perturbation_radius: 1.0
  deadlock: {control_threshold: 0.05, speed_threshold: 0.05, hold_time: 1.0}
run: {time_limit: 120, seed: 1}
