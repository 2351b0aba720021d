# Nav2's warehouse map (config/maps/warehouse.yaml, 1006 x 1674 cells at 0.03 m, 30.2 x 50.2 m, origin
# (-15.1, -25)) with its speed-filter mask (warehouse_speed.yaml): 80 % speed (cost 100/80 = 1.25) on a 6 x 6 m
# crossing in the middle (x -3..3, y -3..3), on 2 x 2 m squares round the pillars and inside the shelves.
# The shelf interiors are unknown (grey 205) in the map, so unknown cells are obstacles here.
# main: from the north-west of the crossing to its south-east corner; cutting through it would be shorter but
#   slower, so the path goes round its east side.
# across_the_crossing: straight over it; a detour round a 6 m wide zone costs more than 6 m at 80 %, so the
#   path crosses it.
# length_of_the_hall: from the south-west corner to the north-east, past the shelves (the cold-plan figure).
# down_an_aisle: between two shelf rows.
# Poses lie on cell centres: map_server publishes the resolution as float32, so a pose on a cell edge could
# fall into the neighbouring cell in the node. Lengths in m, angles in rad.
name: warehouse_speed
description: Nav2 warehouse with its speed mask; the crossing avoided when going round is quicker, crossed when not.
vehicle: {velocity: 1.0, wheelbase: 0.33, max_steer: 0.5235987755982988}
occupancy: ../maps/warehouse.yaml
terrain_mask: {map: ../maps/warehouse_speed.yaml, kind: speed_percent}
map: {occupied_threshold: 65, allow_unknown: false, inflation_radius: 0.0}
planner: {heuristic: dubins, max_resolution: 4, max_planning_time: 10.0}
start: [-4.015, 3.995, 0.0]
goal: [3.995, -3.505]
expect: {avoids_slow: [-3.0, -3.0, 3.0, 3.0]}
queries:
- name: across_the_crossing
  start: [-5.005, 2.495, 0.0]
  goal: [4.985, 2.495]
  expect: {crosses_slow: [-3.0, -3.0, 3.0, 3.0]}
- name: length_of_the_hall
  start: [-12.025, -23.005, 1.5707963267948966]
  goal: [11.975, 21.995]
  expect: {}
- name: down_an_aisle
  start: [-5.515, -20.005, 1.5707963267948966]
  goal: [-5.515, -5.005]
  expect: {}
