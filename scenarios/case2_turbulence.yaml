# Scenario 2 with a Dryden turbulence layer between 200 and 250 m (paper section 6.2, Figure 29).
name: case2_turbulence
description: "Case 2 (x_d = 1000 m) with a turbulence layer at 200-250 m"
mission:
  kind: horizontal
  speed_mps: 7.0
  altitude_m: 300.0
  distance_m: 1000.0
  braking_altitude_m: 2.0
  vertical_reference_accel_mps2: 1.0
  horizontal_reference_accel_mps2: 1.0
environment:
  turbulence: true
  turbulence_intensity: moderate
  turbulence_layer_m: [200.0, 250.0]
sensors:
  enabled: false
