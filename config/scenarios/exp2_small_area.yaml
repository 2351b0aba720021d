# Experiment 2, fig. 7: 10 x 4 m. Our reading of the two obstacles: a long block just ahead of the start (x 1.9-5, y 0.9-2.6) and a wall piece hanging from the top (x 6.5-7.2, y 2.2-4), so the car either passes above the block and drops between them, or dives under the block at once, which the turning radius makes long. (b) plus a small t=3 area (x 8.2-10, y 2.8-4) off the path: same path.
# Lengths in m, angles in rad; the paper's figures are under 'paper'.
name: exp2_small_area
description: 'Experiment 2, fig. 7: 10 x 4 m. Our reading of the two obstacles: a long block just ahead of the start (x 1.9-5, y 0.9-2.6)
  and a wall piece hanging from the top (x 6.5-7.2, y 2.2-4), so the car either passes above the block and drops between them,
  or dives under the block at once, which the turning radius makes long. (b) plus a small t=3 area (x 8.2-10, y 2.8-4) off the path: same path.'
bounds: [0, 0, 10, 4]
vehicle: {velocity: 1.0, wheelbase: 0.33, max_steer: 0.5235987755982988}
start: [1, 3, 0]
goal: [9, 0.5]
default_cost: 1.0
obstacles:
- - [1.9, 0.9]
  - [5.0, 0.9]
  - [5.0, 2.6]
  - [1.9, 2.6]
- - [6.5, 2.2]
  - [7.2, 2.2]
  - [7.2, 4.0]
  - [6.5, 4.0]
terrain:
- label: small t=3
  cost: 3.0
  polygon:
  - [8.2, 2.8]
  - [10.0, 2.8]
  - [10.0, 4.0]
  - [8.2, 4.0]
planner: {heuristic: dubins, max_resolution: 4}
paper: {time_s: 8.08, length_m: 8.98, explored_states: 28}
expect: {same_path_as: exp2_obstacles}
