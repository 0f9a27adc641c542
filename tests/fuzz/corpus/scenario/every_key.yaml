name: every_key
description: every key of docs/scenario-format.md once
world:
  bounds: {min: [-4, -3], max: [4, 3]}
  walls:
    - {name: w1, from: [0, -3], to: [0, -0.3], thickness: 0.2}
    - {name: w2, polygon: [[1, 1], [2, 1], [2, 2]]}
    - {from: [0, 3], to: [0, 0.3], thickness: 0.2}
agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}
agents:
  - {id: a, start: [-2, 0.5], goal: [2, -0.5]}
  - {id: b, start: [-2, -0.5], goal: [3, -1.5], radius: 0.25, max_accel: 2, max_speed: 0.8}
controller:
  dt: 0.05
  barrier_gain: 1.0
  perturbation_radius: 1.0
  pseudo_goal_timeout: 5.0
  goal_tolerance: 0.1
  planner_margin: 0.05
  planner_time_limit: 1.0
  deadlock: {control_threshold: 0.05, speed_threshold: 0.05, hold_time: 1.0}
run: {time_limit: 60, seed: 1}
