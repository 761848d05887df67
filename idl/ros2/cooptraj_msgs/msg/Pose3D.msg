# A rigid pose: translation [m] and roll/pitch/yaw [rad] (paper eq. rotation matrix).
float64 x
float64 y
float64 z
float64 roll
float64 pitch
float64 yaw
