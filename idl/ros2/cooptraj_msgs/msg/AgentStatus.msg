# Agent health and counters, published about once per second.
MessageHeader header
uint8 agent_kind                 # cooptraj::AgentKind
uint8 health                     # cooptraj::Health
string message
float32 lidar_rate_hz
float32 gnss_rate_hz
float32 can_rate_hz
float32 detection_rate_hz
uint64 packets_received
uint64 packets_dropped
uint64 decode_errors
uint64 frames_dropped
int64 clock_offset_ns            # agent clock - GNSS time [ns] (see clock_offset_source)
uint8 clock_offset_source        # cooptraj::ClockOffsetSource: 0 configured, 1 measured on the GNSS stream
int64 gnss_latency_ns            # measured: the GNSS stream's median delay above the offset [ns]; -1 unknown
