name: l_corner_5
description: >
  The L-shaped corridor with three agents in the west leg heading into the south leg
  and two in the south leg heading into the west leg.
world:
  bounds: {min: [-5, -5], max: [1.5, 1.5]}
  walls:
    - {name: inner_block, polygon: [[-5, -5], [-1, -5], [-1, -1], [-5, -1]]}
    - {name: outer_north, polygon: [[-5, 1], [1.5, 1], [1.5, 1.5], [-5, 1.5]]}
    - {name: outer_east, polygon: [[1, -5], [1.5, -5], [1.5, 1], [1, 1]]}
agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}
agents:
  - {id: w1, start: [-3.2, 0.0], goal: [0.0, -3.2]}
  - {id: w2, start: [-4.0, 0.4], goal: [0.4, -4.0]}
  - {id: w3, start: [-4.0, -0.4], goal: [-0.4, -4.0]}
  - {id: s1, start: [0.4, -2.2], goal: [-2.2, 0.4]}
  - {id: s2, start: [-0.4, -2.2], goal: [-2.2, -0.4]}
controller:
  dt: 0.05
  barrier_gain: 1.0
  perturbation_radius: 1.0
  deadlock: {control_threshold: 0.05, speed_threshold: 0.05, hold_time: 1.0}
run: {time_limit: 120, seed: 1}
