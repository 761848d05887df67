# GNSS/INS state of an agent.
MessageHeader header
float64 latitude_deg
float64 longitude_deg
float64 altitude_m               # ellipsoidal height
float64 utm_x                    # easting [m]
float64 utm_y                    # northing [m]
float64 utm_z                    # [m]
int32 utm_zone                   # 1..60, 0 = unknown
bool utm_north
float64 roll                     # [rad]
float64 pitch                    # [rad]
float64 yaw                      # [rad], ENU: 0 = east, counter-clockwise
float64 velocity_east            # [m/s]
float64 velocity_north           # [m/s]
float64 velocity_up              # [m/s]
float64 yaw_rate                 # [rad/s]
uint8 fix_quality                # cooptraj::FixQuality
float64[9] position_covariance   # ENU 3x3 row-major [m^2]
