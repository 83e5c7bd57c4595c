# DSAAM over ROS 1: a sink's acknowledgement on its flow's ack topic (<ns>/ack_<escaped flow>):
# the source may have emitted at most consumed + queue messages of the flow to that sink.
uint64 topology_id
string sink          # sink node name
int64 consumed       # messages of the flow the sink has consumed (cumulative)
int64 request        # [us] event flows: the time the sink asks its source to grant
                     # (PeerInput::request); INT64_MAX: none, other flows
