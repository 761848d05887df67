# One tracked object in the map frame.
uint64 track_id
uint8 track_status               # cooptraj::TrackStatus
uint8 class_label
float32 score
float64 x                        # map frame [m]
float64 y
float64 z
float64 velocity_x               # [m/s]
float64 velocity_y
float64 acceleration_x           # [m/s^2]
float64 acceleration_y
float64 speed                    # [m/s]
float64 acceleration             # along track [m/s^2]
float64 heading                  # [rad]
float64 yaw_rate                 # [rad/s]
float64 length
float64 width
float64 height
int64 lanelet_id                 # 0 = none
int32 lane_id                    # 1 = leftmost in driving direction, 0 = none
int32 lane_count                 # 0 = unknown
float64 frenet_s                 # downtrack [m]
float64 frenet_d                 # crosstrack [m], left positive
uint32 age_frames
uint32 hits
