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
  # Reference shaping: V_yd slews at 5 m/s^2 between phases, each change started
  # early enough for its ramp.  The paper's raw steps (set 0 here) fly only the
  # perfectly symmetric noise-free case: with a 20 m/s velocity error at the apex
  # the throttle drops to 0 (no TVC authority) and the error leaks into the pitch
  # command through a_22 of eq. (18) as soon as the attitude is off vertical, so
  # any sensor noise or disturbance loses the vehicle.
  vertical_reference_accel_mps2: 5.0
  # y_f, not given by the paper: the altitude where the final descent at
  # V_y4 = 1 m/s begins (the braking ramp from 10 m/s ends there).  5 m gives
  # T = 88.8 s against the paper's 88.28 s.
  braking_altitude_m: 5.0
sensors:
  enabled: false                  # the nominal flight; the Monte Carlo turns noise on
