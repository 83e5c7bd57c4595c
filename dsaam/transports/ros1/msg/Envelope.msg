# DSAAM over ROS 1: one message of a flow, on the flow's topic (<ns>/flow_<escaped flow>).
int64 t              # [us] sim time: timestamp of the message
int64 next           # [us] sim time: the flow's next timestamp (> t)
uint64 seq           # index of the message on its flow, from 0
uint64 source_id     # 64-bit hash of the source node's name (dsaam/identity.hpp)
uint64 topology_id   # 64-bit digest of the whole topology (same on every node)
uint8[] payload      # the flow codec's encoding (dsaam::Codec::encode: LCM for LCM types)
