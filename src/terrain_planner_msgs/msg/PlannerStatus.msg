# Outcome and statistics of one planning request.

# Result codes for `code`.
uint8 SUCCESS=0
uint8 NO_PATH=1             # search space exhausted at every resolution tried
uint8 START_IN_COLLISION=2
uint8 GOAL_IN_COLLISION=3
uint8 START_OUTSIDE_MAP=4
uint8 GOAL_OUTSIDE_MAP=5
uint8 INVALID_INPUT=6       # e.g. bad terrain costs, non-normalised quaternion, NaN pose
uint8 TIMEOUT=7             # planning time budget used up
uint8 NO_MAP=8              # no occupancy map received yet
uint8 CANCELED=9            # canceled by its client, superseded by a newer request, or shut down
uint8 GRID_TOO_LARGE=10     # the next resolution's grid would exceed max_grid_states (a memory limit)
uint8 TF_ERROR=11           # a pose's frame has no transform to the map's, or the robot's pose is unknown
uint8 INVALID_PLANNER=12    # the request's planner_id is not one of the planner_ids parameter

# stamp: when planning finished; frame_id: frame of the planned path.
std_msgs/Header header

# One of the constants above.
uint8 code

# Human-readable detail: why the input was rejected, and what each resolution level tried found
# (states explored and generated, time [s]).
string message

# Number of states expanded (taken off the open list) [count], summed over all resolutions tried.
uint32 explored_states

# Number of successor states generated (pushed to the open list) [count], summed over all resolutions tried.
uint32 generated_states

# Resolution level i that produced the path [dimensionless]; 0 if no path was found.
uint32 resolution

# Wall-clock planning time [s].
float64 planning_time

# Geometric length of the path [m]; 0 if no path.
float64 path_length

# Terrain-weighted length of the path [m]: sum over the path of length x terrain cost; 0 if no path.
float64 path_cost

# Time to drive the path at the planner's nominal speed [s]; 0 if no path.
float64 travel_time

# Name of the heuristic used for the search, e.g. "euclidean", "dubins", "dijkstra".
string heuristic

# Length [m] and terrain-weighted length [m] of the search's own path (lattice actions, then the
# analytic shot to the goal if any), before optimisation; equal to path_length / path_cost without it.
float64 lattice_length
float64 lattice_cost

# Time spent optimising the path after the search [s]; 0 when optimisation is off.
float64 optimize_time

# Changes between forward and reverse driving along the path [count]; 0 for a forward-only car.
uint32 cusps

# Length of the path driven in reverse [m]; the path's poses there face against the direction of travel.
float64 reverse_length
