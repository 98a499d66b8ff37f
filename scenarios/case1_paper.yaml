# Scenario 1, first test case, in paper mode: the law (17)-(21) flown as printed, for a
# like-for-like comparison with the paper's results (docs/guidance.md).
#   - mission.guidance: paper         -> raw V_yd steps (+V, -V at y_d, -V_y4 at y_f), no ramps
#   - actuators.throttle_lag: unclipped -> the throttle lag (25) acts on the raw u_T, only its
#     output is limited to [0, 1]: with it the raw law flies the section 6.3 noise, with the
#     physical (clipped) actuator it crashes at the apex (docs/guidance.md, tools/paper_mode_causes.py).
#     In-process and batch engines only (the contract bounds throttle_cmd to [0, 1]).
#   - y_f = 10 m: noise-free this lands near the paper's T = 88.28 s.
#   navigation.mode: paper (raw measured position) is available but lost 1 of 2 noisy seeds;
#   the navigation filter is kept.
name: case1_paper
description: "Case 1 in paper mode: raw reference steps, braking step at y_f = 10 m, unclipped throttle lag"
mission:
  kind: vertical
  speed_mps: 10.0
  altitude_m: 400.0
  guidance: paper
  braking_altitude_m: 10.0
actuators:
  throttle_lag: unclipped
sensors:
  enabled: false                  # the nominal flight; the Monte Carlo turns noise on
