# Case 2 with sensor noise and a 1 s position dropout at the start of the horizontal
# flight: no PoseStamped for 50 sensor ticks; the built-in GNC's filter predicts with
# the IMU alone meanwhile (docs/faults.md, docs/interface.md "Faults").
name: case2_fault_position_dropout
description: "Case 2, 1 s position dropout on entering the horizontal flight"
mission:
  kind: horizontal
  speed_mps: 7.0
  altitude_m: 300.0
  distance_m: 1000.0
  braking_altitude_m: 2.0
  vertical_reference_accel_mps2: 1.0
  horizontal_reference_accel_mps2: 1.0
sensors:
  enabled: true
faults:
  - kind: position_dropout
    trigger: {phase: horizontal}
    duration_s: 1.0
