# Stand-in for bond_core's bond messages, test-only (see test/interfaces/README.md).
# Interface of: ros/bond_core, branch ros2, commit e6d0fc2cf132584778f7bc33a7a4c5c307964d94
#   (bond 4.0.0; Jazzy ships bond 4.1.x, whose definition of this file is the same), path bond/msg/Status.msg
# bond_core is licensed BSD (3-clause). Field and constant declarations (names, types, order,
# values) are those of the original; the comments are ours.

std_msgs/Header header
string id  # which bond
string instance_id  # which process on its side of the bond
bool active

# each side's timeouts, sent along so that a mismatch between the sides shows [s]
float32 heartbeat_timeout
float32 heartbeat_period
