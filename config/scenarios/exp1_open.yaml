# Experiment 1, fig. 3: 12 x 10 m, no obstacles, unit cost everywhere.
# Lengths in m, angles in rad; the paper's figures are under 'paper'.
name: exp1_open
description: 'Experiment 1, fig. 3: 12 x 10 m, no obstacles, unit cost everywhere.'
bounds: [0, 0, 12, 10]
vehicle: {velocity: 1.0, wheelbase: 0.33, max_steer: 0.5235987755982988}
start: [1, 5, 0]
goal: [10, 5]
default_cost: 1.0
planner: {heuristic: dubins, max_resolution: 4}
paper: {explored_states: 31, explored_states_dijkstra: 1572, time_s: 8.08, length_m: 8.98, note: '31 states for every heuristic,
    1572 for Dijkstra'}
expect: {length_m: 8.978, resolution: 1}
