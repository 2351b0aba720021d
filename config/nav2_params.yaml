# terrain_planner in Nav2's planner_server's place (README, "Nav2").
#
#   ros2 run terrain_planner planner_node --ros-args -r __node:=planner_server \
#       --params-file config/nav2_params.yaml
#
# and keep planner_server in the lifecycle_manager's node_names: the manager configures and
# activates this node as it would planner_server. bond_timeout: set it to 0.0 in the manager's
# parameters where the `bond` package is missing (the PyPI route); apt Nav2 has it.
# Parameters not listed here keep the TXT-1 defaults (config/txt1.yaml lists them all).
/**/planner_server:           # any namespace; in Nav2's own params file this block goes under planner_server:
  ros__parameters:
    autostart: false               # the lifecycle_manager drives configure and activate
    nav2_actions: "on"             # serve nav2_msgs' actions and services (refuse to start without them)
    planner_ids: ["GridBased"]     # the stock behaviour trees send planner_id "GridBased"
    request_policy: queue          # planner_server's goal semantics
    global_frame: map
    robot_base_frame: base_link
    transform_tolerance: 0.3
    costmap_clear_service: global_costmap/clear_entirely_global_costmap
    # The controller's default goal checker (SimpleGoalChecker) accepts 0.25 rad of heading error;
    # plan to the goal's heading within less, so the robot can finish where the plan ends.
    use_goal_heading: true
    goal_heading_tolerance: 0.2
    goal_tolerance: 0.1            # [m]: the plan ends within 0.1 m, inside the checker's 0.25 m
    # The TXT-1's outline; with robot_radius also set, the footprint is used (as in Nav2).
    footprint: "[[0.405, 0.18], [0.405, -0.18], [-0.075, -0.18], [-0.075, 0.18]]"
    inflation_radius: 0.05         # a safety margin around obstacles [m]
    max_planning_time: 2.0         # planner_server's default budget of a plan [s]
    # Nav2's maps come from map_server on `map` (transient local), as this node expects.
    replan_on_start: false         # only action goals drive the planner under Nav2
    replan_on_map_update: false
