# Nav2's depot map (config/maps/depot.yaml, 30.2 x 15.4 m at 0.05 m) with its speed-filter mask
# (depot_speed.yaml): a staging area at 75 % speed (x 15.7-26.3, y 7.7-13.4, cost 100/75 = 1.33) and a
# rack bay at 50 % (x 14.3-27.7, y 1.8-7.0, cost 100/50 = 2). The TXT-1 drives four queries:
# main: along the aisle between the two rows of racks would cross 13 m of the 50 % bay; going round below the
#   bay is ~5 m longer but quicker, so the path avoids it.
# over_the_staging_area: a straight run along y = 12.5 would cross 10.6 m of the 75 % area; a dog-leg over its
#   top edge costs less, so the path avoids it.
# across_the_staging_area: from the top wall down to the corridor between the two zones; going round either
#   side is ~11 m longer, so the path crosses the 75 % area.
# open_floor: a trip over the unrestricted west half, for coverage.
# Poses lie on cell centres (x.x25 m): map_server publishes the resolution as float32, so a pose on a cell
# edge could fall into the neighbouring cell in the node. Lengths in m, angles in rad.
name: depot_speed
description: Nav2 depot with its speed mask; slow zones avoided when going round is quicker, crossed when not.
vehicle: {velocity: 1.0, wheelbase: 0.33, max_steer: 0.5235987755982988}
occupancy: ../maps/depot.yaml
terrain_mask: {map: ../maps/depot_speed.yaml, kind: speed_percent}
map: {occupied_threshold: 65, allow_unknown: false, inflation_radius: 0.0}
planner: {heuristic: dubins, max_resolution: 4, max_planning_time: 10.0}
start: [11.525, 4.325, 0.0]
goal: [28.525, 4.325]
expect: {avoids_slow: [14.3, 1.8, 27.7, 7.0]}
queries:
- name: over_the_staging_area
  start: [15.025, 12.525, 0.0]
  goal: [27.525, 12.525]
  expect: {avoids_slow: [15.7, 7.7, 26.3, 13.4]}
- name: across_the_staging_area
  start: [20.525, 14.325, -1.5707963267948966]
  goal: [20.525, 7.325]
  expect: {crosses_slow: [15.7, 7.7, 26.3, 13.4]}
- name: open_floor
  start: [2.025, 2.025, 0.0]
  goal: [10.025, 13.025]
  expect: {}
