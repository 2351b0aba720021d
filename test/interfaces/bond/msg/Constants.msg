# Stand-in for bond_core's bond messages, test-only (see test/interfaces/README.md).
# Interface of: ros/bond_core, branch ros2, commit e6d0fc2cf132584778f7bc33a7a4c5c307964d94
#   (bond 4.0.0; Jazzy ships bond 4.1.x, whose definition of this file is the same), path bond/msg/Constants.msg
# bond_core is licensed BSD (3-clause). Field and constant declarations (names, types, order,
# values) are those of the original; the comments are ours.

# defaults of the bond protocol [s]
float32 DEAD_PUBLISH_PERIOD = 0.05
float32 DEFAULT_CONNECT_TIMEOUT = 10.0
float32 DEFAULT_HEARTBEAT_TIMEOUT = 4.0
float32 DEFAULT_DISCONNECT_TIMEOUT = 2.0
float32 DEFAULT_HEARTBEAT_PERIOD = 1.0

# name of the global parameter that turns heartbeat timeouts off
string DISABLE_HEARTBEAT_TIMEOUT_PARAM=/bond_disable_heartbeat_timeout
