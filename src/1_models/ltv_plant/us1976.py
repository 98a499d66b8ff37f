"""The U.S. Standard Atmosphere 1976, from the ground to 86 km geometric altitude.

Below 86 km the standard is seven layers in geopotential altitude H = r0 z / (r0 + z)
(r0 = 6356.766 km), each with a constant gradient of the molecular-scale temperature T_M:

    H_b [km]    0      11     20     32     47     51     71     84.8520
    L_b [K/km] -6.5    0     +1.0   +2.8    0     -2.8   -2.0

T_M = T_b + L_b (H - H_b); pressure p = p_b (T_b / T_M)^(g0' M0 / (R* L_b)), or
p_b exp(-g0' M0 (H - H_b) / (R* T_b)) where L_b = 0; density rho = p M0 / (R* T_M).  The
constants are the standard's: T0 = 288.15 K, p0 = 101325 Pa, g0' = 9.80665 m^2/(s^2 m'),
R* = 8.31432 J/(mol K), M0 = 28.9644 g/mol (so R* / M0 = 287.05287 J/(kg K), the ISA's), the
speed of sound sqrt(gamma R T) with gamma = 1.4, and Sutherland's viscosity
beta T^1.5 / (T + S), beta = 1.458e-6, S = 110.4 K.

Simplifications, each below the standard's own rounding of its tables:

* The kinetic temperature is taken equal to T_M.  The standard lowers it by the molecular-weight
  ratio M/M0 between 80 and 86 km, by at most 0.04 %; density and pressure do not depend on it.
* Above 86 km the standard switches to a different (diffusive) model.  Here the air above the
  top (84.852 km geopotential) is isothermal at the top's temperature, 186.95 K (the standard's
  kinetic temperature there is 186.87 K, and it keeps it up to 91 km): the pressure and density
  fall exponentially (scale height R T / g0' = 5.5 km), finite at any altitude, so a body that
  climbs out of the atmosphere meets next to no air (at 150 km 9e-11 kg/m^3, where the standard
  has 2e-9) instead of a temperature that would reach 0 K at 183 km.
  Below the sea level the first layer continues (the standard's tables start at -5 km with it).

Between 0 and 11 km this is the ISA troposphere of :mod:`ltv_plant.atmosphere`, and up to 32 km
ISO 2533 and the standard have the same layers and constants (``tests/test_earth.py`` compares
them).
"""
from __future__ import annotations

import math
from typing import NamedTuple

R0_M = 6356766.0
"""Earth radius of the geometric -> geopotential conversion."""
G0_PRIME = 9.80665
R_STAR = 8.31432
"""Universal gas constant of the standard [J/(mol K)]."""
M0 = 28.9644e-3
"""Mean molecular weight of sea-level air [kg/mol]."""
R_SPECIFIC = R_STAR / M0
GAMMA = 1.4
SUTHERLAND_BETA = 1.458e-6
SUTHERLAND_S = 110.4
T0_K = 288.15
P0_PA = 101325.0
TOP_GEOMETRIC_M = 86000.0

LAYER_BASES_M = (0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0, 84852.0)
"""Geopotential altitudes H_b of the layers' bases [m'] (the last one is the top, 86 km geometric)."""
LAPSE_K_PER_M = (-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002)


def _layer_bases() -> tuple[tuple[float, float, float, float], ...]:
    """(H_b, T_b, p_b, L_b) of each layer, integrated upward from the sea level; the last, isothermal, above
    the top.
    """
    out = []
    t, p = T0_K, P0_PA
    for i, lapse in enumerate(LAPSE_K_PER_M):
        out.append((LAYER_BASES_M[i], t, p, lapse))
        dh = LAYER_BASES_M[i + 1] - LAYER_BASES_M[i]
        t, p = _up(t, p, lapse, dh)
    out.append((LAYER_BASES_M[-1], t, p, 0.0))  # above the standard's top: isothermal (module notes)
    return tuple(out)


def _up(t_b: float, p_b: float, lapse: float, dh: float) -> tuple[float, float]:
    """Temperature and pressure dh geopotential metres above a base (t_b, p_b) of gradient ``lapse``."""
    k = G0_PRIME / R_SPECIFIC
    if lapse == 0.0:
        return t_b, p_b * math.exp(-k * dh / t_b)
    t = t_b + lapse * dh
    return t, p_b * math.exp(k / lapse * math.log(t_b / t))


LAYERS = _layer_bases()


class AirProperties(NamedTuple):
    """The state of the air at one altitude (SI units; viscosity in Pa s)."""

    temperature_k: float
    pressure_pa: float
    density_kgpm3: float
    speed_of_sound_mps: float
    viscosity_pas: float


def geopotential_altitude(z_m: float) -> float:
    """H [m'] of the geometric altitude z [m].

    Parameters
    ----------
    z_m : float
        Geometric altitude above the sea level [m].

    Returns
    -------
    float
        Geopotential altitude H = r0 z / (r0 + z) [m'].
    """
    return R0_M * z_m / (R0_M + z_m)


def air(z_m: float) -> AirProperties:
    """The standard atmosphere at geometric altitude z [m] (above 86 km: see the module's notes).

    Parameters
    ----------
    z_m : float
        Geometric altitude above the sea level [m].

    Returns
    -------
    AirProperties
        Temperature [K], pressure [Pa], density [kg/m^3], speed of sound [m/s], viscosity [Pa s].
    """
    h = geopotential_altitude(z_m)
    i = 0
    while i + 1 < len(LAYERS) and h >= LAYERS[i + 1][0]:
        i += 1
    h_b, t_b, p_b, lapse = LAYERS[i]
    t, p = _up(t_b, p_b, lapse, h - h_b)
    return AirProperties(t, p, p / (R_SPECIFIC * t), math.sqrt(GAMMA * R_SPECIFIC * t),
                         SUTHERLAND_BETA * t * math.sqrt(t) / (t + SUTHERLAND_S))


def density(z_m: float) -> float:
    """The density of the standard atmosphere at geometric altitude z [m].

    Parameters
    ----------
    z_m : float
        Geometric altitude above the sea level [m].

    Returns
    -------
    float
        Density [kg/m^3] (:func:`air`).
    """
    return air(z_m).density_kgpm3
