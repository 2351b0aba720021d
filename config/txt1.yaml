# terrain_planner node parameters for the TXT-1 truck (paper: v = 1 m/s, L = 0.33 m, phi_max = pi/6).
#   ros2 run terrain_planner planner_node --ros-args --params-file config/txt1.yaml
# Units: lengths [m], angles [rad], times [s]. Floats must be written with a decimal point
# (ROS parameters are typed: `velocity: 1` would be an integer and be refused).
# `/**/terrain_planner` matches the node in any namespace (plain `terrain_planner:` would only
# match it in the root namespace, and be ignored silently under `-r __ns:=/robot1`).
/**/terrain_planner:
  ros__parameters:
    # Vehicle (Dubins car): speed, axle distance, steering limit -> turning radius L / tan(phi_max) = 0.572 m.
    velocity: 1.0
    wheelbase: 0.33
    max_steering_angle: 0.5235987755982988
    # Steering servo speed: the curvature changes by at most max_steering_rate / (v L) = 9.09 1/m^2 per metre.
    # 3.0 rad/s is an estimate for the TXT-1's stock servo (docs/beyond_the_paper.md, "Continuous curvature"): measure yours.
    max_steering_rate: 3.0
    max_curvature_rate: 0.0        # the same bound in 1/m^2 directly; 0 = from max_steering_rate
    # The truck's outline (Nav2's format), robot frame: x forward, origin at the rear axle's centre.
    # An estimate, not a measurement (docs/beyond_the_paper.md, "Footprint"): 0.48 x 0.36 m, overhangs 0.075 m. Measure yours.
    footprint: "[[0.405, 0.18], [0.405, -0.18], [-0.075, -0.18], [-0.075, 0.18]]"
    robot_radius: 0.0              # a round robot: set it with footprint "[]" (with both set, the footprint is used)
    # Reverse gear: dubins = forward only (the paper); reeds_shepp adds reversing, each metre in reverse
    # costing reverse_penalty metres and each change of direction change_direction_penalty metres.
    motion_model: dubins
    reverse_penalty: 2.0
    change_direction_penalty: 1.0
    # Search: heuristic manhattan | dubins | reeds_shepp | chebyshev | none (Dijkstra).
    heuristic: dubins
    max_resolution: 4
    max_planning_time: 2.0
    max_iterations: 2000000
    max_grid_states: 30000000      # ~50 bytes a state: a finer level needing more is not tried
    goal_tolerance: 0.0            # half-width of the goal square; 0 = half a lattice cell
    use_goal_heading: false
    goal_heading_tolerance: 0.7853981633974483
    anytime: false
    cost_model: integral           # integral | paper_eq5
    # Beyond the paper: Dubins shots to the goal point, exact path optimisation, one finer level on
    # small maps (grids of at most refine_grid_states states). paper_mode: true turns them all off.
    analytic_expansion: true
    optimize_path: true
    continuous_curvature: true     # clothoid turns (G2); the Dubins path, said so in the status, where none fit
    refine_grid_states: 50000
    paper_mode: false
    # Map handling (Nav2 conventions).
    occupied_threshold: 65
    allow_unknown: true
    inflation_radius: 0.0
    terrain_mask_kind: speed_percent   # speed_percent | cost
    max_map_cells: 50000000
    # Replanning and visualisation.
    replan_on_start: true
    replan_on_map_update: true
    publish_explored: true
    max_explored_markers: 5000
    # Also serve nav2_msgs' ComputePathToPose / ComputePathThroughPoses (auto: when Nav2 is installed).
    nav2_actions: auto
    # Lifecycle: configure and activate at start (ros2 run); false under Nav2's lifecycle_manager.
    autostart: true
    # queue: a running plan finishes, the newest request waits (planner_server); latest: a newer one cancels it.
    request_policy: queue
    planner_ids: ["GridBased"]     # the planner_id values goals may name ("" = the first)
    # Frames: plans in global_frame; the robot's pose from TF (global_frame <- robot_base_frame).
    global_frame: map
    robot_base_frame: base_link
    transform_tolerance: 0.3
    costmap_clear_service: global_costmap/clear_entirely_global_costmap
