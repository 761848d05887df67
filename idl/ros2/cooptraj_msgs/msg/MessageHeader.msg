string agent_id                  # e.g. "cav1", "rsu1"
int64 sensor_stamp_ns            # capture time of the data (sensor clock)
int64 receive_stamp_ns           # time the agent received / finished the data
string frame_id                  # frame the payload is expressed in
uint32 sequence_number           # per-agent, per-topic counter
