# Experiment 1, fig. 5 / table I row 2. Our reading: plus a t=2 rectangle (x 4-7, y 0-2.5) under the cross, on the previous best path, so the path goes over the top instead.
# Lengths in m, angles in rad; the paper's figures are under 'paper'.
name: exp1_three_terrains
description: 'Experiment 1, fig. 5 / table I row 2. Our reading: plus a t=2 rectangle (x 4-7, y 0-2.5) under the cross, on
  the previous best path, so the path goes over the top instead.'
bounds: [0, 0, 12, 10]
vehicle: {velocity: 1.0, wheelbase: 0.33, max_steer: 0.5235987755982988}
start: [1, 5, 0]
goal: [10, 5]
default_cost: 1.0
terrain:
- label: cross t=4
  cost: 4.0
  polygon:
  - [3.0, 4.0]
  - [4.0, 4.0]
  - [4.0, 2.5]
  - [7.0, 2.5]
  - [7.0, 4.0]
  - [8.0, 4.0]
  - [8.0, 6.0]
  - [7.0, 6.0]
  - [7.0, 7.5]
  - [4.0, 7.5]
  - [4.0, 6.0]
  - [3.0, 6.0]
- label: bottom t=2
  cost: 2.0
  polygon:
  - [4.0, 0.0]
  - [7.0, 0.0]
  - [7.0, 2.5]
  - [4.0, 2.5]
planner: {heuristic: dubins, max_resolution: 4}
paper: {explored_states: 456, note: 'new path goes over the top, same time and length as before'}
expect: {side: top}
