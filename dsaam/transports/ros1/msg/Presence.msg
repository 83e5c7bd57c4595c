# DSAAM over ROS 1: presence of a node on <ns>/presence, every hello period for the whole run
# (start barrier, liveness, stop and abort).
string node          # DSAAM node name
uint64 topology_id
uint8 phase          # dsaam::ros1::Phase
int64 utime          # [us] sim time reached by the node
string reason        # why, when phase is aborted; else the run note (identity, pacing)
