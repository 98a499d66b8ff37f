"""Fault specifications: the kinds and their parameters (:data:`KINDS`), the triggers, and the
parsing of a scenario's ``faults:`` list into :class:`FaultSpec` (a :class:`FaultSpecError` naming the
field otherwise).

The kinds, the triggers and the durations are described in :mod:`ltv_plant.faults`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..mission import MissionKind

PHASES = {"ascent": 0, "horizontal": 1, "descent": 2, "braking": 3}
"""Phase names a trigger may use (the guidance's phase numbers, ltv_gnc.guidance.Phase)."""


def mission_phases(mission_kind: MissionKind) -> list[str]:
    """The phase names of :data:`PHASES` that a mission of ``mission_kind`` flies through.

    Parameters
    ----------
    mission_kind : MissionKind
        The mission's kind; only a horizontal mission has the ``horizontal`` phase.

    Returns
    -------
    list of str
        The phase names, in flight order.
    """
    return [p for p in PHASES if mission_kind == MissionKind.HORIZONTAL or p != "horizontal"]


MAX_FAULTS = 8
"""Faults per scenario (the fixed layout of the faults contract topic has this many slots)."""

AXES = ("n", "m", "both")
GUST_SHAPES = ("step", "one_minus_cosine")

# kind -> (group, {param: (default, kind, lo, hi, unit, doc)}, size parameter, doc)
# param kinds: 'float', 'int', 'vec3', 'axis', 'state', 'shape', 'opt_float' (None allowed)
KINDS: dict[str, tuple[str, dict, str | None, str]] = {
    "thrust_loss": ("engine", {"fraction": (None, "float", 0.0, 1.0, "1", "thrust lost, fraction of T0")},
                    "fraction", "T = (1 - fraction) T0 delta_T (eq. (26)); mass flow follows the thrust (Isp kept)"),
    "throttle_stuck": ("engine", {"value": (None, "opt_float", 0.0, 1.0, "1",
                                            "throttle state held at this value (omitted: where it is)")},
                       "value", "the throttle actuator state stops following the command"),
    "throttle_lag": ("engine", {"tau_s": (None, "float", 0.001, 100.0, "s", "throttle time constant tau_T")},
                     "tau_s", "a slower throttle: tau_T of eq. (25) replaced"),
    "engine_cutoff": ("engine", {}, None, "no thrust (and no mass flow)"),
    "gimbal_stuck": ("tvc", {"axis": ("both", "axis", None, None, "", "n (pitch channel), m (yaw) or both"),
                             "angle_deg": (None, "opt_float", -45.0, 45.0, "deg",
                                           "stuck at this angle (omitted: where it is)")},
                     "angle_deg", "gimbal state constant whatever the command"),
    "gimbal_slew_loss": ("tvc", {"axis": ("both", "axis", None, None, "", "n, m or both"),
                                 "rate_degps": (None, "float", 0.001, 1000.0, "deg/s", "reduced slew limit")},
                         "rate_degps", "gimbal slew limit of eq. (25) reduced"),
    "gimbal_bias": ("tvc", {"axis": ("both", "axis", None, None, "", "n, m or both"),
                            "bias_deg": (None, "float", -45.0, 45.0, "deg", "offset of the gimbal position")},
                    "bias_deg", "the gimbal settles at command + bias"),
    "rcs_stuck": ("rcs", {"thruster": (None, "int", 1, 4, "", "thruster 1..4 (eq. (32))"),
                          "state": (None, "state", None, None, "", "on or off")},
                  None, "one RCS thruster stuck on or off; delta_l recomputed by eq. (33)"),
    "accel_bias": ("sensors", {"bias_mps2": (None, "vec3", -100.0, 100.0, "m/s^2", "body axes")}, "bias_mps2",
                   "specific-force reading + bias"),
    "gyro_bias": ("sensors", {"bias_radps": (None, "vec3", -10.0, 10.0, "rad/s", "body axes")}, "bias_radps",
                  "body-rate reading + bias"),
    "accel_scale": ("sensors", {"error": (None, "vec3", -1.0, 10.0, "1", "relative scale error per axis")},
                    "error", "specific-force reading x (1 + error)"),
    "gyro_scale": ("sensors", {"error": (None, "vec3", -1.0, 10.0, "1", "relative scale error per axis")},
                   "error", "body-rate reading x (1 + error)"),
    "accel_noise": ("sensors", {"half_width_mps2": (None, "float", 0.0, 100.0, "m/s^2", "extra uniform noise")},
                    "half_width_mps2", "extra uniform noise on each specific-force axis"),
    "gyro_noise": ("sensors", {"half_width_radps": (None, "float", 0.0, 10.0, "rad/s", "extra uniform noise")},
                   "half_width_radps", "extra uniform noise on each body-rate axis"),
    "attitude_frozen": ("sensors", {}, None, "the attitude reading keeps its value of the trigger tick"),
    "position_bias": ("sensors", {"offset_m": (None, "vec3", -1e4, 1e4, "m", "local frame")}, "offset_m",
                      "position reading + offset while active"),
    "position_jump": ("sensors", {"offset_m": (None, "vec3", -1e4, 1e4, "m", "local frame")}, "offset_m",
                      "position reading jumps by the offset at the trigger (usually permanent)"),
    "position_dropout": ("sensors", {}, None, "no position message (PoseStamped) while active"),
    "sensor_delay": ("sensors", {"ticks": (None, "int", 1, 1000, "sensor ticks", "delay")}, "ticks",
                     "every reading is the one of N sensor ticks earlier"),
    "gust": ("environment", {"shape": ("one_minus_cosine", "shape", None, None, "", "step or one_minus_cosine"),
                             "speed_mps": (None, "float", 0.0, 100.0, "m/s", "peak gust speed"),
                             "direction": ((0.0, 0.0, 1.0), "vec3", -1e3, 1e3, "1",
                                           "direction, local frame (normalised)")},
             "speed_mps", "discrete gust added to the wind; its length is duration_s"),
    "command_delay": ("link", {"ticks": (None, "int", 1, 1000, "plant ticks", "delay")}, "ticks",
                      "the plant applies the engine and gimbal commands of N plant ticks earlier"),
    "command_loss": ("link", {}, None, "engine and gimbal commands lost: the last received one is held"),
}


class FaultSpecError(ValueError):
    """A fault that cannot be flown; the message names the field."""


@dataclass(frozen=True)
class Trigger:
    """When a fault starts: at a time, on entry of a phase, or at an altitude crossing."""

    kind: str  # 'time', 'phase', 'altitude'
    time_s: float = 0.0
    phase: int = 0
    altitude_m: float = 0.0
    crossing: str = "up"

    def describe(self) -> dict:
        """The trigger as the scenario writes it (``{"time_s": ...}``, ``{"phase": ...}``, ...)."""
        if self.kind == "time":
            return {"time_s": self.time_s}
        if self.kind == "phase":
            return {"phase": {v: k for k, v in PHASES.items()}[self.phase]}
        return {"altitude_m": self.altitude_m, "crossing": self.crossing}


@dataclass(frozen=True)
class FaultSpec:
    """One fault: its kind, trigger, duration [s] (inf: permanent) and the kind's parameters."""

    kind: str
    trigger: Trigger
    duration_s: float = math.inf  # inf: permanent
    params: tuple = ()  # ((name, value), ...)

    def p(self, name: str):
        """The value of the parameter ``name``.

        Parameters
        ----------
        name : str
            A parameter of the fault's kind (:data:`KINDS`).

        Returns
        -------
        object
            Its value (a float, an int, a tuple of 3, a string, or None).

        Raises
        ------
        KeyError
            When the kind has no such parameter.
        """
        for k, v in self.params:
            if k == name:
                return v
        raise KeyError(name)

    @property
    def group(self) -> str:
        """What the fault acts on: engine, tvc, rcs, sensors, environment or link."""
        return KINDS[self.kind][0]

    @property
    def size(self) -> float:
        """The fault's size (its sweepable parameter; a vector's largest component in magnitude)."""
        name = KINDS[self.kind][2]
        if name is None:
            return 1.0
        v = self.p(name)
        if v is None:
            return math.nan
        if isinstance(v, tuple):
            return max(abs(c) for c in v)
        return float(v)

    def describe(self) -> dict:
        """The fault as the summary lists it (JSON-ready; duration None when permanent)."""
        out = {"kind": self.kind, **{k: (list(v) if isinstance(v, tuple) else v) for k, v in self.params},
               "trigger": self.trigger.describe(),
               "duration_s": None if math.isinf(self.duration_s) else self.duration_s}
        return out


# ----------------------------------------------------------------------------- parsing

def _num(path, v, lo=None, hi=None, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise FaultSpecError(f"{path}: expected {'an integer' if integer else 'a number'}, got {v!r}")
    if integer and not isinstance(v, int):
        raise FaultSpecError(f"{path}: expected an integer, got {v!r}")
    v = int(v) if integer else float(v)
    if not math.isfinite(v):
        raise FaultSpecError(f"{path}: {v!r} is not finite")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise FaultSpecError(f"{path}: {v:g} is out of range; allowed {lo:g} to {hi:g}")
    return v


def parse_fault(raw: Any, path: str, mission_kind: MissionKind = MissionKind.VERTICAL) -> FaultSpec:
    """One ``faults:`` entry -> :class:`FaultSpec`; :class:`FaultSpecError` naming the field otherwise.

    Parameters
    ----------
    raw : object
        The entry as read from the scenario (a mapping).
    path : str
        The scenario path of the entry, for the error messages.
    mission_kind : MissionKind
        The mission's kind (a ``horizontal`` phase trigger needs ``HORIZONTAL``).

    Returns
    -------
    FaultSpec

    Raises
    ------
    FaultSpecError
        Naming the field and what is allowed.
    """
    if not isinstance(raw, dict):
        raise FaultSpecError(f"{path}: expected a mapping with kind, trigger, duration_s and the kind's parameters")
    kind = raw.get("kind")
    if kind not in KINDS:
        raise FaultSpecError(f"{path}.kind: {kind!r} is not a fault kind; allowed: {', '.join(KINDS)}")
    _, pdefs, _, _ = KINDS[kind]
    allowed = ("kind", "trigger", "duration_s", *pdefs)
    for key in raw:
        if key not in allowed:
            raise FaultSpecError(f"{path}.{key}: unknown key for kind {kind}; allowed: {', '.join(allowed)}")
    trig = raw.get("trigger")
    if not isinstance(trig, dict) or len(trig) == 0:
        raise FaultSpecError(f"{path}.trigger: expected a mapping {{time_s: T}}, {{phase: NAME}} or "
                             f"{{altitude_m: H, crossing: up|down}}")
    tkeys = set(trig)
    if tkeys == {"time_s"}:
        trigger = Trigger("time", time_s=_num(f"{path}.trigger.time_s", trig["time_s"], 0.0, 1e5))
    elif tkeys == {"phase"}:
        name = trig["phase"]
        allowed_phases = mission_phases(mission_kind)
        if name not in allowed_phases:
            raise FaultSpecError(f"{path}.trigger.phase: {name!r} is not a phase of a {mission_kind} mission; "
                                 f"allowed: {', '.join(allowed_phases)}")
        trigger = Trigger("phase", phase=PHASES[name])
    elif tkeys in ({"altitude_m"}, {"altitude_m", "crossing"}):
        crossing = trig.get("crossing", "up")
        if crossing not in ("up", "down"):
            raise FaultSpecError(f"{path}.trigger.crossing: {crossing!r}; allowed: up, down")
        trigger = Trigger("altitude", altitude_m=_num(f"{path}.trigger.altitude_m", trig["altitude_m"], 0.0, 1e5),
                          crossing=crossing)
    else:
        raise FaultSpecError(f"{path}.trigger: keys {sorted(tkeys)}; expected exactly one of time_s, phase, "
                             f"altitude_m (with optional crossing: up|down)")
    dur = raw.get("duration_s")
    if dur is None:
        if kind == "gust":
            raise FaultSpecError(f"{path}.duration_s: a gust needs its length duration_s (> 0 s)")
        duration = math.inf
    else:
        if isinstance(dur, bool) or not isinstance(dur, (int, float)) or not math.isfinite(float(dur)) or dur <= 0:
            raise FaultSpecError(f"{path}.duration_s: {dur!r}; allowed a number above 0 s (omit for permanent)")
        duration = float(dur)
    params = []
    for name, (default, pk, lo, hi, unit, _doc) in pdefs.items():
        ppath = f"{path}.{name}"
        if name not in raw:
            if default is None and pk != "opt_float":
                raise FaultSpecError(f"{ppath}: required for kind {kind} ({_doc}, {unit})")
            params.append((name, default))
            continue
        v = raw[name]
        if pk == "float":
            v = _num(ppath, v, lo, hi)
        elif pk == "opt_float":
            v = None if v is None else _num(ppath, v, lo, hi)
        elif pk == "int":
            if kind == "rcs_stuck" and name == "thruster" and isinstance(v, int) and not isinstance(v, bool) \
                    and not 1 <= v <= 4:
                raise FaultSpecError(f"{ppath}: thruster {v} does not exist; the RCS has thrusters 1, 2, 3, 4")
            v = _num(ppath, v, lo, hi, integer=True)
        elif pk == "vec3":
            if isinstance(v, (int, float)) and not isinstance(v, bool) and name == "error":
                v = (v, v, v)
            if not isinstance(v, (list, tuple)) or len(v) != 3:
                raise FaultSpecError(f"{ppath}: expected a list of 3 numbers, got {v!r}")
            v = tuple(_num(ppath, c, lo, hi) for c in v)
        elif pk == "axis":
            if v not in AXES:
                raise FaultSpecError(f"{ppath}: {v!r}; allowed: {', '.join(AXES)}")
        elif pk == "state":
            if v not in ("on", "off"):
                raise FaultSpecError(f"{ppath}: {v!r}; allowed: on, off")
        elif pk == "shape":
            if v not in GUST_SHAPES:
                raise FaultSpecError(f"{ppath}: {v!r}; allowed: {', '.join(GUST_SHAPES)}")
        params.append((name, v))
    if kind == "gust":
        d = dict(params)["direction"]
        if math.sqrt(sum(c * c for c in d)) == 0.0:
            raise FaultSpecError(f"{path}.direction: must not be the zero vector")
    return FaultSpec(kind, trigger, duration, tuple(params))


def parse_faults(raw: Any, path: str = "faults",
                 mission_kind: MissionKind = MissionKind.VERTICAL) -> tuple[FaultSpec, ...]:
    """The scenario's ``faults:`` list, each entry by :func:`parse_fault`.

    Parameters
    ----------
    raw : object
        The list (None: no faults); at most :data:`MAX_FAULTS` entries.
    path : str
        The scenario path of the entry, for the error messages.
    mission_kind : MissionKind
        The mission's kind (a ``horizontal`` phase trigger needs ``HORIZONTAL``).

    Returns
    -------
    tuple of FaultSpec

    Raises
    ------
    FaultSpecError
        Naming the field and what is allowed.
    """
    if raw is None:
        return ()
    if not isinstance(raw, (list, tuple)):
        raise FaultSpecError(f"{path}: expected a list of faults (each a mapping with kind, trigger, ...)")
    if len(raw) > MAX_FAULTS:
        raise FaultSpecError(f"{path}: {len(raw)} faults; allowed at most {MAX_FAULTS}")
    return tuple(parse_fault(f, f"{path}[{i}]", mission_kind) for i, f in enumerate(raw))
