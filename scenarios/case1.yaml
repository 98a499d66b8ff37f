# Scenario 1, first test case (paper section 5.3a): vertical ascent to 400 m at
# 10 m/s, descent at 10 m/s, braking to 1 m/s near the ground.  Values not
# given here are the defaults of src/2_contract/ltv_assembly/scenario.py (the paper's where it has one;
# `ltv keys` lists them).
name: case1
description: "Vertical ascent/descent, V = 10 m/s, y_d = 400 m (Figures 7-14, Table 13)"
mission:
  kind: vertical
  speed_mps: 10.0
  altitude_m: 400.0
  # Guidance (mission.guidance, default capability, docs/guidance.md): the V_yd ramps and
  # the phase changes are planned from what the engine can do at the GNC's mass estimate;
  # 5 m/s^2 is only an upper bound of the ramps.  `ltv plan` checks the mission first.
  vertical_reference_accel_mps2: 5.0
  # y_f, not given by the paper: the altitude where the final descent at V_y4 = 1 m/s
  # begins (the planned braking reaches V_y4 there).  2 m gives T = 87.95 s against the
  # paper's 88.28 s.  The paper's law as printed: scenarios/case1_paper.yaml.
  braking_altitude_m: 2.0
sensors:
  enabled: false                  # the nominal flight; the Monte Carlo turns noise on
