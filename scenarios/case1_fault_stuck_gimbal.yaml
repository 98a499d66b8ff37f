# Case 1 with the pitch-channel gimbal (delta_n) stuck where it is for 0.5 s at t = 20 s
# (ascent at 10 m/s), sensor noise on: the command keeps moving, the gimbal state does not
# (docs/faults.md).
name: case1_fault_stuck_gimbal
description: "Case 1 with sensor noise, gimbal n stuck for 0.5 s in the ascent"
mission:
  kind: vertical
  speed_mps: 10.0
  altitude_m: 400.0
  vertical_reference_accel_mps2: 5.0
  braking_altitude_m: 2.0
sensors:
  enabled: true
faults:
  - kind: gimbal_stuck
    axis: n
    trigger: {time_s: 20.0}
    duration_s: 0.5
