# Experiment 1, fig. 4 / table I row 1. Our reading: a non-convex (plus-shaped) t=4 region in the centre, x 3-8 by y 4-6 crossed with x 4-7 by y 2.5-7.5; going round it is cheaper than crossing it.
# Lengths in m, angles in rad; the paper's figures are under 'paper'.
name: exp1_two_terrains
description: 'Experiment 1, fig. 4 / table I row 1. Our reading: a non-convex (plus-shaped) t=4 region in the centre, x 3.5-7.5
  by y 4-6 crossed with x 4.75-6.25 by y 2.5-7.5; going round it is cheaper than crossing it.'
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
planner: {heuristic: dubins, max_resolution: 4}
paper: {explored_states: 454, note: Dubins heuristic explores least and finds the best path}
