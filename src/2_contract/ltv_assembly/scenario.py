"""Scenario files: schema, defaults (the paper's values) and validation.

A scenario is a YAML mapping of sections.  Every key has a type, an allowed
range and a default; a file gives only what differs from the defaults.
Loading stops with :class:`ScenarioError` on an unknown key, a wrong type or a
value out of range, naming the key and what is allowed; the CLI turns that
into exit code 2 before any run folder is created.
"""
from __future__ import annotations

import copy
import math
import re as _re
from pathlib import Path
from typing import Any

import yaml

from ltv_gnc.gnc import NavigationMode
from ltv_gnc.guidance_types import GuidanceKind
from ltv_msgs_py import rates as default_rates
from ltv_plant import wgs84 as _wgs84
from ltv_plant.earth import EarthModel
from ltv_plant.environment import TurbulenceIntensity
from ltv_plant.mission import MissionKind
from ltv_plant.rigid_body import RatesFrame, VelocityFrame

from . import flight_sensors as _flight_sensors
from .fields import P2, V3, B, Choice, F, Field, Int, S
from .names import SensorModel, ThrottleLag


class ScenarioError(ValueError):
    """A scenario that cannot be flown; the message names the key and the allowed values."""


MAX_FILE_BYTES = 1 << 20
"""A scenario file is at most 1 MiB (the defaults fill about 4 kB)."""
MAX_DEPTH = 20
"""YAML nesting depth at most (a scenario needs 3: mapping, section, list)."""
MAX_ALIASES = 50
"""YAML aliases (*name) at most: a "billion laughs" document expands a few aliases exponentially."""
EXCERPT_CHARS = 80


def excerpt(value, limit: int = EXCERPT_CHARS) -> str:
    """A short, bounded repr of ``value`` for an error message (never walks a huge or deep value)."""
    import reprlib

    r = reprlib.Repr()
    r.maxlevel, r.maxlist, r.maxtuple, r.maxdict, r.maxset = 3, 6, 6, 4, 4
    r.maxstring, r.maxother, r.maxlong = limit, limit, 40
    text = r.repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def did_you_mean(word, candidates) -> str:
    """``; did you mean 'X'?`` naming the closest of ``candidates`` to ``word``, or nothing."""
    import difflib

    close = difflib.get_close_matches(str(word), list(candidates), n=2, cutoff=0.6) if isinstance(word, str) else []
    return f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""


def _key_text(key) -> str:
    return key[:40] + ("..." if len(key) > 40 else "") if isinstance(key, str) else excerpt(key, 40)


class _BoundedLoader(yaml.SafeLoader):
    """yaml.SafeLoader with a bounded nesting depth and number of aliases (no YAML bomb, no deep recursion)."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise ScenarioError(f"more than {MAX_ALIASES} YAML aliases (*name); a scenario needs none")
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise ScenarioError(f"YAML nested deeper than {MAX_DEPTH} levels; a scenario needs 3")
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        """A key given twice in one mapping is refused (YAML would keep the last one, silently)."""
        if isinstance(node, yaml.MappingNode):
            first: dict = {}
            merge_line = None
            for key_node, _value in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":  # '<<: *anchor' merges are YAML's own overriding
                    here = key_node.start_mark.line + 1
                    if merge_line is not None:
                        raise ScenarioError(f"line {here}: duplicate merge key '<<' (first given at line "
                                            f"{merge_line}); merge several mappings with one '<<: [*a, *b]'")
                    merge_line = here
                    continue
                key = self.construct_object(key_node, deep=True)
                here = key_node.start_mark.line + 1
                try:
                    seen = key in first
                except TypeError:
                    continue  # an unhashable key: YAML's own error follows
                if seen:  # on another line, or twice on one line ({a: 1, a: 2})
                    raise ScenarioError(f"line {here}: duplicate key '{_key_text(key)}' "
                                        f"(first given at line {first[key]}); a key may appear once in a mapping")
                first[key] = here
        return super().construct_mapping(node, deep=deep)


# YAML 1.2 floats: PyYAML follows YAML 1.1, where 1e-3 and 1e+07 (no dot) are strings, yet the messages print
# limits in that form; the resolver added here reads them as numbers (what YAML 1.1 calls a float is unchanged).
_BoundedLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    _re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def safe_yaml(text: str, what: str):
    """Parse ``text`` (a scenario or a --set value) with the bounded safe loader; ScenarioError on any problem."""
    loader = _BoundedLoader(text)
    try:
        return loader.get_single_data()
    except ScenarioError as exc:
        raise ScenarioError(f"{what}: {exc}") from None
    except yaml.YAMLError as exc:
        first = str(exc).strip().splitlines()
        raise ScenarioError(f"{what}: not valid YAML: {excerpt(' '.join(first[:3]), 160)}") from None
    except RecursionError:
        raise ScenarioError(f"{what}: YAML nested too deeply") from None
    finally:
        loader.dispose()


SCHEMA: dict[str, dict[str, Field]] = {
    "mission": {
        "kind": Choice(MissionKind, MissionKind.VERTICAL, "scenario 1 (vertical) or 2 (horizontal flight)"),
        "speed_mps": F(10.0, 0.5, 40.0, "m/s", "V, the module of the velocity in every phase (5.2)"),
        "altitude_m": F(400.0, 5.0, 5000.0, "m", "y_d"),
        "distance_m": F(0.0, 0.0, 10000.0, "m", "x_d (horizontal scenario)"),
        "lateral_target_m": F(0.0, -1000.0, 1000.0, "m", "z_d"),
        "braking_altitude_m": F(2.0, 0.5, 500.0, "m", "y_f: where the final descent at V_y4 begins (not in the paper; "
                                "capability guidance brakes so as to reach V_y4 there, paper mode steps to V_y4 "
                                "there)"),
        "braking_speed_mps": F(1.0, 0.1, 5.0, "m/s", "V_y4"),
        "vertical_reference_accel_mps2": F(5.0, 0.0, 30.0, "m/s^2", "upper bound of the V_yd ramps (capability "
                                           "guidance; 0: only the vehicle's capability bounds them)"),
        "horizontal_reference_accel_mps2": F(1.0, 0.01, 30.0, "m/s^2", "slew of V_xd"),
        "position_reference_speed_mps": F(0.5, 0.01, 10.0, "m/s", "top speed of the x reference to x_d"),
        "position_reference_accel_mps2": F(0.05, 0.001, 10.0, "m/s^2", "acceleration limit of the x reference"),
        "settle_speed_mps": F(0.05, 0.001, 5.0, "m/s", "|V_x| below which the descent starts after the stop"),
        "guidance": Choice(GuidanceKind, GuidanceKind.CAPABILITY,
                           "shaped: V_yd ramps at vertical_reference_accel_mps2 (0: raw steps); capability: ramps and "
                           "phase changes planned from what the vehicle can do at the GNC's mass estimate, checked by "
                           "the planner before flying (ltv plan); paper: the law as printed, raw V_yd steps, braking "
                           "at y_f; optimal: capability up to the descent, then the fuel-optimal descent (lossless "
                           "convexification, ltv_gnc.optimal) solved from the navigated state and tracked"),
        "optimal_resolve_hz": F(1.0, 0.0, 10.0, "Hz", "optimal guidance: re-solves of the descent per second from the "
                                "navigated state (0: only at the start of the descent and at each retarget)"),
        "retarget": Field((), "retargets", doc="diverts: a list of {at_time_s | at_altitude_m, x_m, z_m}, the new "
                          "landing target from that time or from that altitude of the descent on (ltv_gnc.retarget)"),
        "thrust_margin": F(0.7, 0.05, 1.0, "", "share of the excess thrust T0/m - g a planned ramp may use"),
        "min_thrust_ratio": F(0.5, 0.0, 0.95, "", "thrust kept >= this x weight while a ramp accelerates downward"),
        "propellant_reserve_kg": F(2.0, 0.0, 1000.0, "kg", "the planner refuses a mission that would land with less"),
    },
    "initial": {
        "position_m": V3((0.0, 0.1, 0.0), -1e4, 1e4, "m", "y0 = 0.1 m (5.2)"),
        "velocity_mps": V3((0.0, 0.1, 0.0), -50.0, 50.0, "m/s", "Vy0 = 0.1 m/s"),
        "pitch_deg": F(90.0, 0.0, 180.0, "deg", "theta0"),
    },
    "vehicle": {
        "mass_initial_kg": F(100.0, 1.0, 10000.0, "kg"),
        "propellant_kg": F(70.0, 0.0, 9999.0, "kg"),
        "isp_s": F(230.0, 1.0, 1000.0, "s"),
        "thrust_max_n": F(1200.0, 1.0, 1e6, "N", "T0"),
        "rcs_thrust_n": F(5.0, 0.0, 1e4, "N", "R"),
        "diameter_m": F(0.6, 0.01, 10.0, "m", "d"),
        "reference_length_m": F(1.0, 0.01, 50.0, "m", "l"),
        "focus_offset_m": F(0.4, -5.0, 5.0, "m", "x_F"),
        "x_cm_initial_m": F(0.666, 0.0, 50.0, "m"),
        "x_cm_final_m": F(0.456, 0.0, 50.0, "m"),
        "inertia_initial_kgm2": V3((10.0, 15.0, 15.0), 1e-3, 1e6, "kg m^2", "A, B, C full (Table 12)"),
        "inertia_final_kgm2": V3((3.0, 7.0, 7.0), 1e-3, 1e6, "kg m^2", "A, B, C dry"),
    },
    "actuators": {
        "tau_throttle_s": F(0.5, 0.001, 10.0, "s"),
        "tau_gimbal_n_s": F(0.1, 0.001, 10.0, "s"),
        "tau_gimbal_m_s": F(0.1, 0.001, 10.0, "s"),
        "tau_roll_s": F(0.1, 0.001, 10.0, "s"),
        "gimbal_max_deg": F(10.0, 0.1, 45.0, "deg"),
        "throttle_lag": Choice(ThrottleLag, ThrottleLag.CLIPPED,
                               "clipped: the throttle command is limited to [0, 1] before the lag (a real actuator); "
                               "unclipped: the lag acts on the raw u_T and only its output is limited (paper "
                               "reproduction, in-process and batch engines only: the contract bounds throttle_cmd)"),
        "gimbal_rate_max_degps": F(120.0, 1.0, 1000.0, "deg/s", "slew limit; 60 deg/s loses the attitude loops "
                                   "to sensor noise (ltv_plant/vehicle.py)"),
    },
    "gains": {f"k{i}": F(v, 0.0, 100.0) for i, v in
              zip(range(1, 11), (3.9, 2.5, 2.0, 5.5, 2.2, 6.9, 0.32, 0.7, 1.0, 0.7))},
    "rcs": {
        "gain": F(4.5, 0.01, 100.0, "", "PWPF K_m"),
        "tau_s": F(0.85, 0.001, 100.0, "s", "PWPF tau_m"),
        "u_on": F(0.45, 1e-6, 100.0, "", "Schmitt trigger on level"),
        "u_off": F(0.15, 0.0, 100.0, "", "Schmitt trigger off level (< u_on)"),
    },
    "rates": {
        "plant_hz": F(default_rates.PLANT_HZ, 1.0, 2000.0, "Hz", "plant period = base tick"),
        "integrator_substeps": Int(default_rates.INTEGRATOR_SUBSTEPS, 1, 100, "RK4 steps per plant period"),
        "sensors_hz": F(default_rates.SENSORS_HZ, 1.0, 2000.0, "Hz"),
        "gnc_hz": F(default_rates.GNC_HZ, 1.0, 2000.0, "Hz"),
        "rcs_hz": F(default_rates.RCS_HZ, 1.0, 2000.0, "Hz"),
    },
    "environment": {
        "wind_mps": V3((0.0, 0.0, 0.0), -50.0, 50.0, "m/s", "uniform wind, local frame"),
        "turbulence": B(False, "Dryden turbulence (MIL-F-8785C low altitude)"),
        "turbulence_intensity": Choice(TurbulenceIntensity, TurbulenceIntensity.LIGHT),
        "turbulence_layer_m": P2((200.0, 250.0), 0.0, 20000.0, "m"),
        "airspeed_floor_mps": F(5.0, 0.1, 100.0, "m/s", "frozen-field floor at hover"),
    },
    "sensors": {
        "model": Choice(SensorModel, SensorModel.PAPER,
                        "paper: truth plus the uniform noise of section 6.3 on the IMU and pose topics; flight: also "
                        "the IMU, GNSS and altimeter of the imu, gnss and altimeter sections on their own topics, and "
                        "the built-in GNC navigates on them (docs/sensors.md)"),
        "enabled": B(True, "add sensor noise"),
        "attitude_noise_deg": F(1.0 / 60.0, 0.0, 10.0, "deg", "uniform +-, per axis (6.3)"),
        "position_noise_m": F(0.3, 0.0, 100.0, "m", "uniform +-, per axis (6.3)"),
        "rate_noise_radps": F(0.0, 0.0, 10.0, "rad/s"),
        "accel_noise_mps2": F(0.0, 0.0, 100.0, "m/s^2"),
        "noise_hold_s": F(0.0, 0.0, 60.0, "s", "each draw held this long, a whole multiple of 1/rates.sensors_hz "
                          "(0: a new draw every sample; docs/results.md, Table 13)"),
        "noise_correlation_s": F(0.0, 0.0, 1e4, "s", "first-order Gauss-Markov correlation time of the noise "
                                 "(0: none; ltv_plant/sensors.py)"),
    },
    "navigation": {
        "mode": Choice(NavigationMode, NavigationMode.ESTIMATOR, "estimator: position and velocity from the "
                       "IMU+position filter; truth: the true state; paper: raw measured position and attitude, true "
                       "velocity and body rates"),
        "accel_sigma_mps2": F(0.5, 1e-6, 100.0, "m/s^2", "filter process noise"),
    },
    "dispersion": {
        "cd_sigma": F(0.05, 0.0, 1.0, "", "1 sigma, relative (6.3)"),
        "focus_sigma": F(0.05, 0.0, 1.0),
        "mass_sigma": F(0.02, 0.0, 1.0),
        "inertia_sigma": F(0.02, 0.0, 1.0),
    },
    "run": {
        "seed": Int(0, 0, 2 ** 63 - 1),
        "timeout_s": F(600.0, 1.0, 1e5, "s", "simulated time limit"),
        "touchdown_arm_altitude_m": F(1.0, 0.0, 100.0, "m"),
        "crash_speed_mps": F(2.0, 0.1, 100.0, "m/s", "touchdown faster than this is a crash"),
        "record_every": Int(1, 1, 1000, "keep every n-th tick in the time history"),
    },
    "earth": {
        "model": Choice(EarthModel, EarthModel.FLAT,
                        "flat: uniform gravity, not rotating (the LTV plant's, the default); round: a sphere of "
                        "radius_m, inverse-square gravity; wgs84: the WGS-84 ellipsoid with J2 gravity. The LTV flies "
                        "any in the launch frame of the site (docs/model.md, section 8)"),
        "radius_m": F(_wgs84.MEAN_RADIUS_M, 1.0, 1e9, "m",
                      "round: the sphere's radius (default the WGS-84 mean radius)"),
        "rotating": B(True, "round, wgs84: the Earth turns at rotation_radps about its axis (flat: never)"),
        "rotation_radps": F(_wgs84.ROTATION_RADPS, -0.01, 0.01, "rad/s", "the Earth's rotation rate (WGS-84)"),
        "gm_m3ps2": F(_wgs84.GM_M3PS2, 1.0, 1e21, "m^3/s^2", "round, wgs84: the gravitational parameter mu"),
        "j2": F(_wgs84.J2, -0.1, 0.1, "", "wgs84: the second zonal harmonic (0: inverse-square gravity)"),
        "semi_major_axis_m": F(_wgs84.SEMI_MAJOR_AXIS_M, 1.0, 1e9, "m", "wgs84: the equatorial radius a"),
        "inverse_flattening": F(_wgs84.INVERSE_FLATTENING, 2.0, 1e12, "", "wgs84: 1/f (at least 2: a polar radius "
                                "of at least half the equatorial one)"),
    },
    "site": {
        "latitude_deg": F(0.0, -90.0, 90.0, "deg", "the pad's geodetic latitude (origin of the launch frame)"),
        "longitude_deg": F(0.0, -180.0, 180.0, "deg", "the pad's longitude"),
        "altitude_m": F(0.0, -500.0, 10000.0, "m", "the pad's altitude above the ellipsoid"),
        "azimuth_deg": F(0.0, -360.0, 360.0, "deg", "the launch azimuth: X0 of the launch frame, clockwise from north"),
    },
    "body": {
        "enabled": B(False, "fly this generic rigid body (no engine, no RCS, no GNC) instead of the LTV: ltv verify"),
        "check_case": S("", doc="the reference data's case (e.g. Atmos_01: ltv verify compares with "
                        "DIR/Atmos_01*/*.csv); empty: from the scenario's name"),
        "mass_kg": F(1.0, 1e-6, 1e7, "kg"),
        "inertia_kgm2": V3((1.0, 1.0, 1.0), 1e-12, 1e9, "kg m^2", "Ixx, Iyy, Izz about the centre of mass, body axes"),
        "inertia_products_kgm2": V3((0.0, 0.0, 0.0), -1e9, 1e9, "kg m^2", "Ixy, Ixz, Iyz (integrals of x y dm...: the "
                                    "tensor holds their negatives)"),
        "reference_area_m2": F(0.0, 0.0, 1e4, "m^2", "S of the aerodynamic coefficients"),
        "span_m": F(1.0, 1e-6, 1e3, "m", "b: reference length of the roll and yaw damping"),
        "chord_m": F(1.0, 1e-6, 1e3, "m", "c: reference length of the pitch damping"),
        "cd": F(0.0, 0.0, 100.0, "", "drag coefficient C_D (drag opposite the air-relative velocity)"),
        "clp": F(0.0, -1e3, 1e3, "", "roll damping C_lp on p b / 2V"),
        "cmq": F(0.0, -1e3, 1e3, "", "pitch damping C_mq on q c / 2V"),
        "cnr": F(0.0, -1e3, 1e3, "", "yaw damping C_nr on r b / 2V"),
        "latitude_deg": F(0.0, -90.0, 90.0, "deg", "initial geodetic latitude"),
        "longitude_deg": F(0.0, -180.0, 180.0, "deg", "initial longitude"),
        "altitude_m": F(0.0, -5000.0, 86000.0, "m",
                        "initial altitude above the ellipsoid (U.S. 1976 atmosphere's range)"),
        "velocity_ned_mps": V3((0.0, 0.0, 0.0), -1e4, 1e4, "m/s", "initial velocity, north/east/down axes"),
        "velocity_relative_to": Choice(VelocityFrame, VelocityFrame.EARTH, "the initial velocity is relative to the "
                                       "Earth or inertial (in north/east/down axes either way)"),
        "euler_deg": V3((0.0, 0.0, 0.0), -360.0, 360.0, "deg", "initial yaw, pitch, roll from local north-east-down "
                        "(3-2-1; pitch within +-90)"),
        "rates_dps": V3((0.0, 0.0, 0.0), -1e5, 1e5, "deg/s", "initial body rates p, q, r"),
        "rates_relative_to": Choice(RatesFrame, RatesFrame.INERTIAL, "the initial body rates are relative to the "
                                    "inertial frame, to the Earth, or to the local north-east-down frame"),
        "wind_ned_mps": V3((0.0, 0.0, 0.0), -500.0, 500.0, "m/s", "wind (air velocity, towards) north/east/down at "
                           "wind_altitude_m"),
        "wind_altitude_m": F(0.0, -5000.0, 1e5, "m", "the altitude where the wind is wind_ned_mps"),
        "wind_shear_ned_per_s": V3((0.0, 0.0, 0.0), -10.0, 10.0, "1/s", "change of the wind per metre of altitude "
                                   "(0: steady)"),
        "duration_s": F(30.0, 0.001, 1e5, "s", "simulated time (the flight ends earlier below altitude 0)"),
        "step_s": F(0.01, 1e-5, 1.0, "s", "RK4 step; run.record_every keeps every n-th in the history"),
    },
}
SCHEMA.update(_flight_sensors.SECTIONS)

TOP_KEYS = ("name", "description", *SCHEMA, "faults", "fault_draws")
"""``faults``: a list of fault specifications (ltv_plant/faults/, docs/faults.md), validated there."""

_NAME = _re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")


def _coerce(path: str, field: Field, value):
    def num(v):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ScenarioError(f"{path}: expected {field.allowed()}, got {excerpt(v)}")
        try:
            v = float(v)
        except OverflowError:  # a YAML integer beyond the float range
            v = math.inf if v > 0 else -math.inf
        if not math.isfinite(v):
            raise ScenarioError(f"{path}: {excerpt(v)} is not finite; allowed {field.allowed()}")
        if (field.lo is not None and v < field.lo) or (field.hi is not None and v > field.hi):
            raise ScenarioError(f"{path}: {v:g} is out of range; allowed {field.allowed()}")
        return v

    if field.kind == "float":
        return num(value)
    if field.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{path}: expected {field.allowed()}, got {excerpt(value)}")
        num(value)
        return int(value)
    if field.kind == "bool":
        if not isinstance(value, bool):
            raise ScenarioError(f"{path}: expected {field.allowed()}, got {excerpt(value)}")
        return value
    if field.kind == "str":
        if not isinstance(value, str) or (field.choices and value not in field.choices):
            raise ScenarioError(f"{path}: expected {field.allowed()}, got {excerpt(value)}")
        return value
    if field.kind == "retargets":
        from ltv_gnc.retarget import RetargetError, parse_retargets

        try:
            return tuple(r.describe() for r in parse_retargets(value, path))
        except RetargetError as exc:
            raise ScenarioError(str(exc)) from None
    n = 3 if field.kind == "vec3" else 2
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise ScenarioError(f"{path}: expected {field.allowed()}, got {excerpt(value)}")
    return tuple(num(v) for v in value)


def defaults() -> dict:
    return {sec: {k: f.default for k, f in fields.items()} for sec, fields in SCHEMA.items()}


def validate(raw: Any, source: str = "scenario", overridden: frozenset[str] = frozenset()) -> dict:
    """Validate a parsed YAML mapping against SCHEMA; return the full configuration.

    ``overridden``: the ``section.key`` names that came from ``--set`` (:func:`load`); a check that
    refuses one of them names it as ``--set section.key``, not as a key of ``source``.
    """
    if not isinstance(raw, dict):
        raise ScenarioError(f"{source}: a scenario must be a mapping of sections ({', '.join(TOP_KEYS)})")
    cfg = defaults()
    cfg["name"] = Path(source).stem
    cfg["description"] = ""
    cfg["faults"] = []
    cfg["fault_draws"] = []
    for key, value in raw.items():
        if key not in TOP_KEYS:
            raise ScenarioError(f"{source}: unknown key '{_key_text(key)}'{did_you_mean(key, TOP_KEYS)} allowed "
                                f"top-level keys: {', '.join(TOP_KEYS)}")
        if key in ("faults", "fault_draws"):
            continue
        if key in ("name", "description"):
            if not isinstance(value, str):
                raise ScenarioError(f"{source}: {key}: expected a string, got {excerpt(value)}")
            limit = 64 if key == "name" else 4096
            if len(value) > limit:
                raise ScenarioError(f"{source}: {key}: {len(value)} characters, at most {limit} allowed: "
                                    f"{excerpt(value)}")
            if key == "name" and not _NAME.fullmatch(value):
                raise ScenarioError(f"{source}: name: {excerpt(value)} is not allowed; use letters, digits, '.', "
                                    "'_' and '-' (it names the run folder)")
            cfg[key] = value
            continue
        if value is None:
            continue
        if not isinstance(value, dict):
            raise ScenarioError(f"{source}: {key}: expected a mapping of {', '.join(SCHEMA[key])}")
        for sub, v in value.items():
            if sub not in SCHEMA[key]:
                raise ScenarioError(f"{source}: unknown key '{key}.{_key_text(sub)}'{did_you_mean(sub, SCHEMA[key])} "
                                    f"allowed keys in '{key}': {', '.join(SCHEMA[key])}")
            if v is None and SCHEMA[key][sub].default is None:  # a key whose null means another's value (imu.*)
                continue
            cfg[key][sub] = _coerce(f"{source}: {key}.{sub}", SCHEMA[key][sub], v)
    _cross_checks(cfg, source, overridden)
    _earth_body_checks(cfg, source)
    if raw.get("faults") is not None:
        from ltv_plant.faults import FaultSpecError, parse_faults

        try:
            specs = parse_faults(raw["faults"], "faults", cfg["mission"]["kind"])
        except FaultSpecError as exc:
            raise ScenarioError(f"{source}: {exc}") from None
        cfg["faults"] = [f.describe() for f in specs]
    if raw.get("fault_draws") is not None:
        from ltv_plant.faults import FaultSpecError, validate_draws

        try:
            cfg["fault_draws"] = validate_draws(raw["fault_draws"], "fault_draws", cfg["mission"]["kind"])
        except FaultSpecError as exc:
            raise ScenarioError(f"{source}: {exc}") from None
        n = len(cfg["faults"]) + len(cfg["fault_draws"])
        if n > 8:
            raise ScenarioError(f"{source}: fault_draws: {n} faults with faults:; allowed at most 8 in all")
    return cfg


def _hz(rate: float) -> str:
    """A rate as a message shows it: at most 3 decimals (50 / 3 Hz reads ``16.667``)."""
    return f"{rate:.3f}".rstrip("0").rstrip(".")


def _flight_sensor_checks(cfg: dict, source: str) -> None:
    """``sensors.model: flight``: the sensors' specifications, the IMU's rate against the plant's (the plant
    rate raised to a faster IMU's) and the GNC's (a whole number of samples per GNC tick).
    """
    if cfg["sensors"]["model"] != SensorModel.FLIGHT:
        return
    try:
        imu = _flight_sensors.imu_spec(cfg)
        _flight_sensors.gnss_spec(cfg)
        _flight_sensors.altimeter_spec(cfg)
    except ValueError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    r = cfg["rates"]
    plant_hz = _flight_sensors.imu_plant_hz(imu.rate_hz, r["plant_hz"])
    if plant_hz is None:
        raise ScenarioError(f"{source}: imu.rate_hz: {imu.rate_hz:g} Hz does not fit rates.plant_hz "
                            f"({_hz(r['plant_hz'])} Hz); allowed: plant_hz / n, or plant_hz * n (the plant rate is "
                            "then raised to the IMU's)")
    r["plant_hz"] = plant_hz
    n = round(imu.rate_hz / r["gnc_hz"])
    if n < 1 or imu.rate_hz / n != r["gnc_hz"]:
        raise ScenarioError(f"{source}: imu.rate_hz: {imu.rate_hz:g} Hz must be a whole multiple of rates.gnc_hz "
                            f"({_hz(r['gnc_hz'])} Hz): the navigation reads a whole number of samples per GNC tick")
    try:
        _flight_sensors.flight_sensor_spec(cfg)
        from ltv_plant.flight_sensors.suite import FlightSensorBlock

        FlightSensorBlock(_flight_sensors.flight_sensor_spec(cfg))  # the GNSS and the altimeter on the IMU's tick
    except ValueError as exc:
        raise ScenarioError(f"{source}: {exc}") from None


def _cross_checks(cfg: dict, source: str, overridden: frozenset[str] = frozenset()) -> None:
    _flight_sensor_checks(cfg, source)
    v, m, r = cfg["vehicle"], cfg["mission"], cfg["rates"]
    if v["propellant_kg"] >= v["mass_initial_kg"]:
        raise ScenarioError(f"{source}: vehicle.propellant_kg: {v['propellant_kg']:g} must be below "
                            f"vehicle.mass_initial_kg ({v['mass_initial_kg']:g})")
    if cfg["rcs"]["u_off"] >= cfg["rcs"]["u_on"]:
        raise ScenarioError(f"{source}: rcs.u_off: {cfg['rcs']['u_off']:g} must be below rcs.u_on "
                            f"({cfg['rcs']['u_on']:g})")
    if m["kind"] == MissionKind.HORIZONTAL and m["distance_m"] <= 0.0:
        raise ScenarioError(f"{source}: mission.distance_m: must be above 0 for a horizontal mission")
    for i, ev in enumerate(m["retarget"]):
        if ev.get("at_altitude_m", 0.0) >= m["altitude_m"]:
            raise ScenarioError(f"{source}: mission.retarget[{i}].at_altitude_m: {ev['at_altitude_m']:g} m is not "
                                f"below mission.altitude_m ({m['altitude_m']:g} m): the descent never passes it")
        if ev.get("at_time_s", 0.0) > cfg["run"]["timeout_s"]:
            raise ScenarioError(f"{source}: mission.retarget[{i}].at_time_s: {ev['at_time_s']:g} s is after "
                                f"run.timeout_s ({cfg['run']['timeout_s']:g} s)")
    if m["braking_altitude_m"] >= m["altitude_m"]:
        raise ScenarioError(f"{source}: mission.braking_altitude_m: {m['braking_altitude_m']:g} must be below "
                            f"mission.altitude_m ({m['altitude_m']:g})")
    lo, hi = cfg["environment"]["turbulence_layer_m"]
    if lo >= hi:
        raise ScenarioError(f"{source}: environment.turbulence_layer_m: the lower bound {lo:g} must be below "
                            f"the upper bound {hi:g}")
    base = r["plant_hz"]
    for key in ("sensors_hz", "gnc_hz", "rcs_hz"):
        n = round(base / r[key])
        if n < 1 or base / n != r[key]:  # exactly plant_hz / n: no rate is rounded to a tick count
            ns = range(max(1, n - 1), max(1, n - 1) + 3)
            inexact = next((k for k in ns if float(_hz(base / k)) != base / k), None)  # 16.667 is not 50 / 3
            full = f"; such a rate is given in full, {base / inexact!r} for n = {inexact}" if inexact else ""
            where = f"--set rates.{key}" if f"rates.{key}" in overridden else f"{source}: rates.{key}"
            plant = f"{_hz(base)} Hz{', from --set' if 'rates.plant_hz' in overridden else ''}"
            raise ScenarioError(f"{where}: {r[key]!r} Hz is not rates.plant_hz ({plant}) divided by "
                                f"a whole number of plant ticks; allowed: plant_hz / n for n = 1, 2, 3, ... "
                                f"(near it: {', '.join(_hz(base / k) for k in ns)} Hz{full})")
    n_sens, n_gnc = round(base / r["sensors_hz"]), round(base / r["gnc_hz"])
    from ltv_plant.sensors import hold_ticks

    try:
        hold_ticks(cfg["sensors"]["noise_hold_s"], 1.0 / r["sensors_hz"])
    except ValueError:
        raise ScenarioError(f"{source}: sensors.noise_hold_s: {cfg['sensors']['noise_hold_s']:g} s is not a whole "
                            f"multiple of the sensor period 1/rates.sensors_hz = {1.0 / r['sensors_hz']:g} s; "
                            f"allowed: 0 or k / {r['sensors_hz']:g} Hz for k = 1, 2, 3, ...") from None
    if n_gnc % n_sens:  # docs/interface.md: the sensors run on every GNC tick
        raise ScenarioError(f"{source}: rates.sensors_hz: {r['sensors_hz']:g} Hz must be a whole multiple of "
                            f"rates.gnc_hz ({r['gnc_hz']:g} Hz): the GNC needs a sensor reading on each of its ticks")


def _earth_body_checks(cfg: dict, source: str) -> None:
    """The body section: a real inertia, whole steps, a pitch within +-90 deg (the LTV flies every Earth model)."""
    b = cfg["body"]
    if not b["enabled"]:
        return
    import numpy as np

    from ltv_plant.rigid_body import inertia_problem, inertia_tensor

    why = inertia_problem(inertia_tensor(b["inertia_kgm2"], b["inertia_products_kgm2"]))
    if why:
        raise ScenarioError(f"{source}: body.inertia_kgm2, body.inertia_products_kgm2: the inertia tensor is {why}; "
                            "allowed: a positive-definite tensor of a real mass distribution")
    if abs(b["euler_deg"][1]) > 90.0:
        raise ScenarioError(f"{source}: body.euler_deg: pitch {b['euler_deg'][1]:g} is out of range; "
                            "allowed -90 to 90 deg")
    if b["rates_relative_to"] == RatesFrame.NED and abs(b["latitude_deg"]) >= 90.0 - 1e-9:
        raise ScenarioError(f"{source}: body.rates_relative_to: ned at body.latitude_deg {b['latitude_deg']:g}: the "
                            "local north-east-down frame is not defined at a pole; allowed: inertial or earth there, "
                            "or a latitude within (-90, 90) deg")
    steps = b["duration_s"] / b["step_s"]
    if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
        raise ScenarioError(f"{source}: body.step_s: {b['step_s']:g} s must divide body.duration_s "
                            f"({b['duration_s']:g} s) into whole steps")
    if not np.isfinite(steps) or steps > 1e8:
        raise ScenarioError(f"{source}: body.step_s: {steps:.3g} steps; allowed at most 1e8")


def load(path: str | Path, overrides: dict | None = None) -> dict:
    """Read, merge ``overrides`` (same shape as the file) and validate a scenario file."""
    p = Path(path)
    try:
        if not p.is_file():
            raise ScenarioError(f"{excerpt(str(path))}: no such scenario file")
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ScenarioError(f"{path}: {size} bytes; a scenario file is at most {MAX_FILE_BYTES} bytes")
        with open(p, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"{excerpt(str(path))}: cannot read the scenario file: {exc.strerror or exc}") from None
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError(f"{path}: a scenario file is at most {MAX_FILE_BYTES} bytes")
    if b"\x00" in data:
        raise ScenarioError(f"{path}: a binary file (NUL bytes; UTF-16?), not a YAML scenario; save it as UTF-8")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); "
                            "save the scenario as UTF-8") from None
    raw = safe_yaml(text, str(path))
    raw = {} if raw is None else raw
    if overrides:
        check_overrides(overrides)
        raw = merge(raw, overrides)
    overridden = frozenset(f"{sec}.{key}" for sec, subs in (overrides or {}).items() if isinstance(subs, dict)
                           for key in subs)
    cfg = validate(raw, str(path), overridden)
    cfg["source"] = str(p)
    return cfg


def check_overrides(overrides: dict, what: str = "--set") -> None:
    """Each key and value of ``overrides`` (``--set section.key=value``) on its own, named as ``--set``
    (not as if it were in the scenario file): an unknown key with the closest ones, a value outside
    its range.  What depends on other keys is checked with the merged scenario.
    """
    sections = [k for k in TOP_KEYS if k not in ("faults", "fault_draws")]
    for sec, subs in overrides.items():
        if sec in ("faults", "fault_draws", "name", "description"):
            continue  # checked with the scenario (a list, or a string)
        if sec not in SCHEMA:
            dotted = f"{sec}.{next(iter(subs))}" if isinstance(subs, dict) and subs else str(sec)
            raise ScenarioError(f"{what} {_key_text(dotted)}: unknown section '{_key_text(sec)}'"
                                f"{did_you_mean(sec, sections)} allowed: {', '.join(sections)} "
                                "('ltv keys' lists the keys)")
        if not isinstance(subs, dict):
            continue
        for sub, value in subs.items():
            if sub not in SCHEMA[sec]:
                elsewhere = [f"{o}.{sub}" for o in SCHEMA if sub in SCHEMA[o]]  # the right key, another section
                hint = (f"; did you mean {' or '.join(repr(k) for k in elsewhere)}?" if elsewhere else
                        did_you_mean(f"{sec}.{sub}", [f"{sec}.{k}" for k in SCHEMA[sec]]))
                raise ScenarioError(f"{what} {sec}.{_key_text(sub)}: unknown key{hint} "
                                    f"allowed keys in '{sec}': {', '.join(SCHEMA[sec])} ('ltv keys {sec}' lists them)")
            _coerce(f"{what} {sec}.{sub}", SCHEMA[sec][sub], value)


def _merge_fault_items(base, items: dict):
    """``--set faults.I.KEY=V`` (``items`` = {"I.KEY": V, ...}) into the list of faults ``base``."""
    faults = copy.deepcopy(base) if isinstance(base, list) else []
    for path, v in items.items():
        head, _, rest = str(path).partition(".")
        try:
            i = int(head)
        except ValueError:
            raise ScenarioError(f"--set faults.{path}: expected faults.INDEX.KEY=VALUE (e.g. faults.0.fraction=0.2) "
                                f"or faults=[...]") from None
        if not 0 <= i <= len(faults):
            raise ScenarioError(f"--set faults.{path}: index {i} out of range; the scenario has {len(faults)} "
                                f"fault(s) (use {len(faults)} to append)")
        if i == len(faults):
            faults.append({})
        if not isinstance(faults[i], dict):
            raise ScenarioError(f"--set faults.{path}: faults[{i}] is not a mapping")
        if not rest:
            faults[i] = v
            continue
        node = faults[i]
        keys = rest.split(".")
        for key in keys[:-1]:
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                raise ScenarioError(f"--set faults.{path}: faults[{i}].{key} is not a mapping")
        node[keys[-1]] = v
    return faults


def merge(base: dict, extra: dict) -> dict:
    out = copy.deepcopy(base) if isinstance(base, dict) else {}
    for k, v in extra.items():
        if k == "faults" and isinstance(v, dict):
            out[k] = _merge_fault_items(out.get(k), v)
            continue
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = v
    return out
