# Scenario 1, first test case, in paper mode: the law (17)-(21) flown as printed, for a
# like-for-like comparison with the paper's results (docs/guidance.md).
#   - mission.guidance: paper  -> raw V_yd steps (+V, -V at y_d, -V_y4 at y_f), no ramps
#   - navigation.mode: paper   -> the GNC reads the raw measured position and attitude
#                                 (section 6.3 noise) and the true velocity and body rates
#   - y_f = 13 m: noise-free this lands at T = 88.32 s, V = 0.98 m/s (paper: 88.28 s)
name: case1_paper
description: "Case 1 in paper mode: raw reference steps, braking at y_f = 13 m, raw measured position"
mission:
  kind: vertical
  speed_mps: 10.0
  altitude_m: 400.0
  guidance: paper
  braking_altitude_m: 13.0
navigation:
  mode: paper
sensors:
  enabled: false                  # the nominal flight; the Monte Carlo turns noise on
