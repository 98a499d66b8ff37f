# Case 1 (scenarios/case1.yaml) with a 10 % engine thrust loss from the start of the
# descent, for ever: T = 0.9 T0 delta_T (docs/faults.md).  The built-in GNC lands.
name: case1_fault_thrust_loss
description: "Case 1, 10 % thrust loss (fraction of T0) from the descent on"
mission:
  kind: vertical
  speed_mps: 10.0
  altitude_m: 400.0
  vertical_reference_accel_mps2: 5.0
  braking_altitude_m: 2.0
sensors:
  enabled: false
faults:
  - kind: thrust_loss
    fraction: 0.1
    trigger: {phase: descent}
