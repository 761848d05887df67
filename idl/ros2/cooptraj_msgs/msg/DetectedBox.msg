# One detected 3D box in the header's frame.
float64 center_x
float64 center_y
float64 center_z
float64 length                   # along heading [m]
float64 width                    # [m]
float64 height                   # [m]
float64 yaw                      # heading of the length axis [rad]
float32 score                    # confidence in [0, 1]
uint8 class_label                # cooptraj::ObjectClass
uint32 point_count               # LiDAR points in the cluster
int32 capture_offset_ns          # mean firing time of its points minus header.sensor_stamp_ns [ns]
float64[9] position_covariance   # 3x3 row-major, [m^2]
float32 visible_length           # extent of its returns along the length axis [m]; 0 = not given (all measured)
float32 visible_width            # ... along the width axis [m] (a grown partial view: grown away from the sensor)
