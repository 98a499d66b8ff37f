# Scenario 2 with x_d = 500 m (the Table 14 Monte Carlo case) in paper mode: the law
# (17)-(21) flown as printed, for a like-for-like comparison with the paper's results
# (docs/guidance.md; the same settings as scenarios/case1_paper.yaml).
#   - mission.guidance: paper         -> raw V_yd steps (+V, -V after the stop, -V_y4 at y_f);
#     V_xd keeps its 1 m/s^2 ramp (the raw horizontal step never settles with a +-10 deg gimbal)
#   - actuators.throttle_lag: unclipped -> the throttle lag (25) acts on the raw u_T, only its
#     output is limited to [0, 1] (in-process and batch engines only)
#   - y_f = 10 m, as in case 1's paper mode.
name: case2_500_paper
description: "Case 2 (x_d = 500 m) in paper mode: raw reference steps, braking step at y_f = 10 m, unclipped throttle lag"
mission:
  kind: horizontal
  speed_mps: 7.0
  altitude_m: 300.0
  distance_m: 500.0
  guidance: paper
  braking_altitude_m: 10.0
  horizontal_reference_accel_mps2: 1.0
actuators:
  throttle_lag: unclipped
sensors:
  enabled: false
