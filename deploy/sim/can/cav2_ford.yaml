# CAV2 (the paper's Ford Fusion) CAN mapping for deploy/sim/dbc/cooptraj_sim_ford.dbc.
# vehicle_state: read by edge_agent (cooptraj::can::VehicleStateConfig) to turn
#   decoded signals into VehicleState, and by cooptraj-sim's CAN encoder, inverted.
# sim_can: what only the simulator needs (cooptraj::sim::CanEncoderConfig).
vehicle_state:
  speed: {message: EngVehicleSpThrottle2, signal: Veh_V_ActlEng}   # kph
  wheel_speeds:                                                    # FL, FR, RL, RR (rad/s)
    - {message: WheelSpeed_CG1, signal: WhlFl_W_Meas}
    - {message: WheelSpeed_CG1, signal: WhlFr_W_Meas}
    - {message: WheelSpeed_CG1, signal: WhlRl_W_Meas}
    - {message: WheelSpeed_CG1, signal: WhlRr_W_Meas}
  # Ford Fusion 2017 tyre 235/45R18: (18 in * 25.4 / 2 + 0.45 * 235) mm = 0.334 m.
  wheel_radius_m: 0.334
  yaw_rate: {message: Yaw_Data, signal: VehYaw_W_Actl, invert: true}   # the DBC's is clockwise positive
  steering_angle: {message: Steering_Wheel_Data_CG1, signal: SteWhlRelInit_An_Sns}  # deg, left positive
  steering_ratio: 14.8
  gear: {message: TransGear_Data, signal: GearLvrPos_D_Actl}
  gear_values: {Park: park, Reverse: reverse, Neutral: neutral, Drive: drive}
  extra_signals:
    - Accel_Data.VehLongAcc_A_Actl
    - Accel_Data.VehLatAcc_A_Actl
    - Brake_Data.BrkMstrCyl_P_Actl
    - Brake_Data.BpedDrvAppl_B_Actl
  frame_id: base_link

sim_can:
  longitudinal_accel: {message: Accel_Data, signal: VehLongAcc_A_Actl}
  lateral_accel: {message: Accel_Data, signal: VehLatAcc_A_Actl}
  brake_pressure: {message: Brake_Data, signal: BrkMstrCyl_P_Actl}
  brake_pressed: {message: Brake_Data, signal: BpedDrvAppl_B_Actl}
  interface: can0
  default_period_ms: 20
  period_ms:                        # the DBC's GenMsgCycleTime
    Steering_Wheel_Data_CG1: 10
    Yaw_Data: 20
    Accel_Data: 20
    Brake_Data: 20
    EngVehicleSpThrottle2: 20
    WheelSpeed_CG1: 20
    TransGear_Data: 100
