# Scenario 1, first test case (paper section 5.3a): vertical ascent to 400 m at
# 10 m/s, descent at 10 m/s, braking to 1 m/s near the ground.  Values not
# given here are the defaults of ltv/scenario.py (the paper's where it has one).
name: case1
description: "Vertical ascent/descent, V = 10 m/s, y_d = 400 m (Figures 7-14, Table 13)"
mission:
  kind: vertical
  speed_mps: 10.0
  altitude_m: 400.0
  # Capability guidance (ltv_gnc/guidance.py): every V_yd ramp is limited to what the
  # engine can deliver at the GNC's mass estimate (70 % of T0/m - g up, at most 0.5 g
  # down so the thrust keeps its attitude authority), bounded by this value, and
  # filtered with the throttle lag; the braking start follows from the descent speed.
  # mission.guidance=paper flies the law as printed (raw V_yd steps, braking at y_f).
  vertical_reference_accel_mps2: 5.0
  # y_f, not given by the paper: the altitude where the final descent at V_y4 = 1 m/s
  # begins (the braking is planned to reach V_y4 there).  2 m gives T = 87.9 s against
  # the paper's 88.28 s.
  braking_altitude_m: 2.0
sensors:
  enabled: false                  # the nominal flight; the Monte Carlo turns noise on
