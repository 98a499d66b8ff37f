# Case 1 with sensor noise and a 1 s position dropout in the descent, when the vehicle
# falls through 200 m: no PoseStamped for 50 sensor ticks; the built-in GNC's filter
# predicts with the IMU alone meanwhile (docs/faults.md, docs/interface.md "Faults").
name: case1_fault_position_dropout
description: "Case 1, 1 s position dropout at 200 m in the descent"
mission:
  kind: vertical
  speed_mps: 10.0
  altitude_m: 400.0
  vertical_reference_accel_mps2: 5.0
  braking_altitude_m: 2.0
sensors:
  enabled: true
faults:
  - kind: position_dropout
    trigger: {altitude_m: 200.0, crossing: down}
    duration_s: 1.0
