name: doorway
description: >
  Two agents on the left of a wall with a 0.6 m gap (narrower than two agents side by
  side) must pass to the right. Mirror-symmetric about y = 0: both straight-line paths
  cross the gap centre at the same moment, the configuration in which plain SBC deadlocks.
world:
  bounds: {min: [-4, -3], max: [4, 3]}
  walls:
    - {name: wall_lower, from: [0, -3], to: [0, -0.3], thickness: 0.2}
    - {name: wall_upper, from: [0, 0.3], to: [0, 3], thickness: 0.2}
agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}
agents:
  - {id: a, start: [-2, 0.5], goal: [2, -0.5]}
  - {id: b, start: [-2, -0.5], goal: [2, 0.5]}
controller:
  dt: 0.05
  barrier_gain: 1.0
  perturbation_radius: 1.0
  deadlock: {control_threshold: 0.05, speed_threshold: 0.05, hold_time: 1.0}
run: {time_limit: 60, seed: 1}
