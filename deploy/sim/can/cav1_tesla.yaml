# CAV1 (the paper's Tesla) CAN mapping for deploy/sim/dbc/cooptraj_sim_tesla.dbc.
# vehicle_state: read by edge_agent (cooptraj::can::VehicleStateConfig) to turn
#   decoded signals into VehicleState, and by cooptraj-sim's CAN encoder, inverted.
# sim_can: what only the simulator needs (cooptraj::sim::CanEncoderConfig).
vehicle_state:
  speed: {message: DI_speed, signal: DI_vehicleSpeed}          # kph
  wheel_speeds:                                                # FL, FR, RL, RR (kph)
    - {message: ESP_wheelSpeeds, signal: ESP_wheelSpeedFL}
    - {message: ESP_wheelSpeeds, signal: ESP_wheelSpeedFR}
    - {message: ESP_wheelSpeeds, signal: ESP_wheelSpeedRL}
    - {message: ESP_wheelSpeeds, signal: ESP_wheelSpeedRR}
  yaw_rate: {message: RCM_inertial1, signal: RCM_yawRate}      # rad/s, CCW positive
  steering_angle: {message: SCCM_steeringAngleSensor, signal: SCCM_steeringAngle}  # deg, left positive
  steering_ratio: 10.3                                         # steering-wheel / road-wheel angle
  gear: {message: DI_systemStatus, signal: DI_gear}
  gear_values: {P: park, R: reverse, N: neutral, D: drive}
  extra_signals:
    - RCM_inertial1.RCM_longitudinalAccel
    - RCM_inertial1.RCM_lateralAccel
    - ESP_brakePressure.ESP_masterCylinderPressure
    - DI_systemStatus.DI_brakePedalState
  frame_id: base_link

sim_can:
  longitudinal_accel: {message: RCM_inertial1, signal: RCM_longitudinalAccel}
  lateral_accel: {message: RCM_inertial1, signal: RCM_lateralAccel, invert: true}  # the DBC's is right positive
  brake_pressure: {message: ESP_brakePressure, signal: ESP_masterCylinderPressure}
  brake_pressed: {message: DI_systemStatus, signal: DI_brakePedalState}
  interface: can0
  default_period_ms: 20
  period_ms:                        # the DBC's GenMsgCycleTime
    RCM_inertial1: 10
    DI_systemStatus: 100
    SCCM_steeringAngleSensor: 10
    ESP_brakePressure: 20
    ESP_wheelSpeeds: 20
    DI_speed: 20
