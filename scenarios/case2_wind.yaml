# Scenario 2 with a uniform lateral wind W_z = 1 m/s (paper section 6.2, Figure 28).
name: case2_wind
description: "Case 2 (x_d = 1000 m) with uniform lateral wind W_z = 1 m/s"
mission:
  kind: horizontal
  speed_mps: 7.0
  altitude_m: 300.0
  distance_m: 1000.0
  braking_altitude_m: 2.0
  vertical_reference_accel_mps2: 1.0
  horizontal_reference_accel_mps2: 1.0
environment:
  wind_mps: [0.0, 0.0, 1.0]
sensors:
  enabled: false
