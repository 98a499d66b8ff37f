# Scenario 2, second test case (paper section 5.3b): ascent to 300 m at 7 m/s,
# horizontal flight at 7 m/s to x_d = 1000 m, descent at 7 m/s, braking.
name: case2
description: "Ascent, horizontal flight to x_d = 1000 m, descent; V = 7 m/s, y_d = 300 m (Figures 15-25)"
mission:
  kind: horizontal
  speed_mps: 7.0
  altitude_m: 300.0
  distance_m: 1000.0
  braking_altitude_m: 2.0
  vertical_reference_accel_mps2: 1.0     # upper bound of the planned V_yd ramps
  horizontal_reference_accel_mps2: 1.0
sensors:
  enabled: false
