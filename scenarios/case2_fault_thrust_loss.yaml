# Case 2 (scenarios/case2.yaml) with a 10 % engine thrust loss from the start of the
# horizontal flight (cruise), for ever: T = 0.9 T0 delta_T (docs/faults.md).
name: case2_fault_thrust_loss
description: "Case 2, 10 % thrust loss in cruise (from the horizontal phase on)"
mission:
  kind: horizontal
  speed_mps: 7.0
  altitude_m: 300.0
  distance_m: 1000.0
  braking_altitude_m: 2.0
  vertical_reference_accel_mps2: 1.0
  horizontal_reference_accel_mps2: 1.0
sensors:
  enabled: false
faults:
  - kind: thrust_loss
    fraction: 0.1
    trigger: {phase: horizontal}
