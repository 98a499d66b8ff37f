# Case 2 with sensor noise and the pitch-channel gimbal (delta_n) stuck where it is
# for 1 s, 10 s into the horizontal flight (docs/faults.md).
name: case2_fault_stuck_gimbal
description: "Case 2, gimbal n stuck for 1 s in cruise"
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
  - kind: gimbal_stuck
    axis: n
    trigger: {time_s: 60.0}
    duration_s: 1.0
