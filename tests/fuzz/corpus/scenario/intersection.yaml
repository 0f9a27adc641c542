name: intersection
description: >
  Two perpendicular 1.6 m corridors crossing at the origin. One agent comes from the
  west leg heading east, the other from the south leg heading north, at the same
  distance from the centre: symmetric about the line y = x.
world:
  bounds: {min: [-4, -4], max: [4, 4]}
  walls:
    - {name: block_ne, polygon: [[0.8, 0.8], [4, 0.8], [4, 4], [0.8, 4]]}
    - {name: block_nw, polygon: [[-4, 0.8], [-0.8, 0.8], [-0.8, 4], [-4, 4]]}
    - {name: block_sw, polygon: [[-4, -4], [-0.8, -4], [-0.8, -0.8], [-4, -0.8]]}
    - {name: block_se, polygon: [[0.8, -4], [4, -4], [4, -0.8], [0.8, -0.8]]}
agent_defaults: {radius: 0.2, max_accel: 1.0, max_speed: 0.5}
agents:
  - {id: a, start: [-3, 0], goal: [3, 0]}
  - {id: b, start: [0, -3], goal: [0, 3]}
controller:
  dt: 0.05
  barrier_gain: 1.0
  perturbation_radius: 1.0
  deadlock: {control_threshold: 0.05, speed_threshold: 0.05, hold_time: 1.0}
run: {time_limit: 60, seed: 1}
