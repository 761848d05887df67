# Vehicle state decoded from CAN.
MessageHeader header
float64 speed_mps
float64 yaw_rate                 # [rad/s]
float64 steering_angle           # road-wheel angle [rad]
uint8 gear                       # cooptraj::Gear
CanSignal[] signals              # every decoded signal, raw list
