# One polygonal patch of terrain with a uniform traversal cost.

# Human-readable name of the terrain kind, e.g. "gravel", "mud". Informational only.
string label

# Relative traversal cost per metre [dimensionless], finite and > 0.
# 1.0 = plain ground; 2.0 = every metre here costs as much as 2 m of plain ground.
# A value <= 0, NaN or infinite is invalid input.
float32 cost

# Outline of the region [m], in the frame of the enclosing TerrainLayer's header.frame_id.
# At least 3 points; z is ignored. The polygon is closed implicitly (last point joins the first).
geometry_msgs/Polygon polygon
