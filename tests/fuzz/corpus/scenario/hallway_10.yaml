name: hallway_10
description: >
  The 1.6 m hallway, 12 m long, with five agents at each end walking head-on to the
  other end.
world:
  bounds: {min: [-6, -1.5], max: [6, 1.5]}
  walls:
    - {name: wall_north, from: [-6, 1.0], to: [6, 1.0], thickness: 0.4}
    - {name: wall_south, from: [-6, -1.0], to: [6, -1.0], thickness: 0.4}
agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}
agents:
  - {id: w1, start: [-2.6, 0.0], goal: [4.6, 0.0]}
  - {id: w2, start: [-3.6, 0.4], goal: [5.4, 0.4]}
  - {id: w3, start: [-3.6, -0.4], goal: [5.4, -0.4]}
  - {id: w4, start: [-4.6, 0.4], goal: [3.6, 0.4]}
  - {id: w5, start: [-4.6, -0.4], goal: [3.6, -0.4]}
  - {id: e1, start: [2.6, 0.0], goal: [-4.6, 0.0]}
  - {id: e2, start: [3.6, 0.4], goal: [-5.4, 0.4]}
  - {id: e3, start: [3.6, -0.4], goal: [-5.4, -0.4]}
  - {id: e4, start: [4.6, 0.4], goal: [-3.6, 0.4]}
  - {id: e5, start: [4.6, -0.4], goal: [-3.6, -0.4]}
controller:
  dt: 0.05
  barrier_gain: 1.0
  perturbation_radius: 1.0
  deadlock: {control_threshold: 0.05, speed_threshold: 0.05, hold_time: 1.0}
run: {time_limit: 120, seed: 1}
