# Beyond the paper (issue 13): the robot starts in a dead-end aisle 1.0 m wide, facing its closed end.
# A U-turn needs 2 rho = 1.14 m plus the truck's width, so a forward-only car is stuck (NO_PATH, with
# the footprint and without it); with reverse gear it backs out. Lengths in m, angles in rad.
name: dead_end_aisle
description: 'Start 1 m from the closed end of a 1.0 m aisle (x 3-7, y 1.5-2.5), facing it; the goal lies
  behind, outside the aisle. Forward only: no path. Reeds-Shepp: back out.'
bounds: [0, 0, 8, 4]
vehicle:
  velocity: 1.0
  wheelbase: 0.33
  max_steer: 0.5235987755982988
  # TXT-1 outline estimate (docs/beyond_the_paper.md, "Footprint"): rear axle at the origin, x forward.
  footprint: [[0.405, 0.18], [0.405, -0.18], [-0.075, -0.18], [-0.075, 0.18]]
start: [6.0, 2.0, 0.0]
goal: [1.0, 1.0]
obstacles:
- [[3.0, 1.3], [7.2, 1.3], [7.2, 1.5], [3.0, 1.5]]   # lower wall
- [[3.0, 2.5], [7.2, 2.5], [7.2, 2.7], [3.0, 2.7]]   # upper wall
- [[7.0, 1.5], [7.2, 1.5], [7.2, 2.5], [7.0, 2.5]]   # closed end
planner: {heuristic: dubins, max_resolution: 4, motion_model: reeds_shepp}
expect: {forward_only: NO_PATH, reverses: true}
