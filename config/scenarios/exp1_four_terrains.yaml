# Experiment 1, fig. 6 / table I row 3. Our reading: plus a t=3 rectangle (x 4-7, y 7.5-10) over the cross: the column x = 5.5 is covered from y = 0 to 10, every route crosses costly terrain, and the t=2 one is cheapest.
# Lengths in m, angles in rad; the paper's figures are under 'paper'.
name: exp1_four_terrains
description: 'Experiment 1, fig. 6 / table I row 3. Our reading: plus a t=3 rectangle (x 4-7, y 7.5-10) over the cross: the
  column x = 5.5 is covered from y = 0 to 10, every route crosses costly terrain, and the t=2 one is cheapest.'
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
- label: top t=3
  cost: 3.0
  polygon:
  - [4.0, 7.5]
  - [7.0, 7.5]
  - [7.0, 10.0]
  - [4.0, 10.0]
planner: {heuristic: dubins, max_resolution: 4}
paper: {explored_states: 732, note: path crosses the t=2 area}
expect: {side: bottom, crosses: bottom t=2}
