"""Physical constants (SI). See MODEL_NOTES, 'Units and constants'."""

G0 = 9.80665
"""Standard gravity [m/s^2]; used for gravity and for the mass flow of eq. (7)."""

R_AIR = 287.05287
"""Specific gas constant of dry air [J/(kg K)] (ISA)."""

ISA_T0 = 288.15
ISA_P0 = 101325.0
ISA_LAPSE = 0.0065
ISA_EXPONENT = 5.25588
SUTHERLAND_MU_REF = 1.458e-6
SUTHERLAND_S = 110.4
