# Terrain traversal costs over the map: polygonal regions and/or a per-cell cost grid.
#
# Cost of a point = the HIGHEST cost among all regions that contain it and the grid cell that
# covers it; where neither applies, default_cost. All costs are relative costs per metre
# [dimensionless], finite and > 0 (1.0 = plain ground). Costs <= 0, NaN or infinite are invalid
# input (obstacles belong in the occupancy map, not here).

# frame_id: frame of the region polygons and of the grid origin; stamp: time of the data.
std_msgs/Header header

# Cost where no region and no grid cell applies [dimensionless], must be > 0 (usually 1.0).
float32 default_cost

# Polygonal regions; may overlap (highest cost wins, see above). May be empty.
TerrainRegion[] regions

# Geometry of the optional cost grid, as in nav_msgs/OccupancyGrid: resolution [m/cell],
# width and height [cells], origin [m] = pose of cell (0,0)'s outer corner in header.frame_id.
# Ignored when costs is empty.
nav_msgs/MapMetaData info

# Optional per-cell cost grid [dimensionless], row-major like OccupancyGrid.data:
# cell (x, y) is costs[y * info.width + x]. Either empty (no grid) or exactly
# info.width * info.height values, each finite and > 0.
float32[] costs
