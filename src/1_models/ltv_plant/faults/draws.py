"""A campaign's ``fault_draws``: faults whose values are distributions, checked at both ends of every
distribution (:func:`validate_draws`) and drawn per member from its own generator (:func:`draw_faults`).
"""
from __future__ import annotations

from ..mission import MissionKind
from .spec import MAX_FAULTS, FaultSpecError, parse_fault


def _is_dist(v) -> bool:
    return isinstance(v, dict) and len(v) == 1 and next(iter(v)) in ("uniform", "choice")


def _leaves(entry, prefix=()):
    """Paths of the distribution leaves of a ``fault_draws`` entry, in a fixed (sorted) order."""
    out = []
    for key in sorted(entry, key=str):
        v = entry[key]
        if _is_dist(v):
            out.append(prefix + (key,))
        elif isinstance(v, dict):
            out += _leaves(v, prefix + (key,))
    return out


def _substitute(entry, picks: dict):
    out = {}
    for key, v in entry.items():
        if key == "probability":
            continue
        if _is_dist(v):
            out[key] = picks[(key,)]
        elif isinstance(v, dict) and not _is_dist(v):
            sub = {p[1:]: val for p, val in picks.items() if p[0] == key}
            out[key] = _substitute(v, sub)
        else:
            out[key] = v
    return out


def _check_dist(path: str, v) -> list:
    """The values a distribution can take at its ends (for validation)."""
    kind, arg = next(iter(v.items()))
    if kind == "uniform":
        if (not isinstance(arg, (list, tuple)) or len(arg) != 2
                or any(isinstance(a, bool) or not isinstance(a, (int, float)) for a in arg) or not arg[0] <= arg[1]):
            raise FaultSpecError(f"{path}: uniform expects [lo, hi] with lo <= hi, got {arg!r}")
        return [float(arg[0]), float(arg[1])]
    if not isinstance(arg, (list, tuple)) or not arg:
        raise FaultSpecError(f"{path}: choice expects a non-empty list, got {arg!r}")
    return list(arg)


def validate_draws(raw, path: str = "fault_draws", mission_kind: MissionKind = MissionKind.VERTICAL) -> list:
    """Check a ``fault_draws`` list (each entry a fault whose values may be {uniform: [lo, hi]} or
    {choice: [...]}, plus ``probability``); every end of every distribution must give a valid fault.

    Parameters
    ----------
    raw : object
        The scenario's ``fault_draws`` list (None: none).
    path : str
        The scenario path of the entry, for the error messages.
    mission_kind : MissionKind
        The mission's kind (a ``horizontal`` phase trigger needs ``HORIZONTAL``).

    Returns
    -------
    list of dict
        Copies of the entries.

    Raises
    ------
    FaultSpecError
        Naming the field and what is allowed.
    """
    if raw is None:
        return []
    if not isinstance(raw, (list, tuple)):
        raise FaultSpecError(f"{path}: expected a list of fault distributions")
    if len(raw) > MAX_FAULTS:
        raise FaultSpecError(f"{path}: {len(raw)} entries; allowed at most {MAX_FAULTS}")
    for i, entry in enumerate(raw):
        p = f"{path}[{i}]"
        if not isinstance(entry, dict):
            raise FaultSpecError(f"{p}: expected a mapping (a fault whose values may be distributions)")
        prob = entry.get("probability", 1.0)
        if isinstance(prob, bool) or not isinstance(prob, (int, float)) or not 0.0 <= prob <= 1.0:
            raise FaultSpecError(f"{p}.probability: {prob!r}; allowed a number from 0 to 1")
        leaves = _leaves(entry)
        ends = {}
        for leaf in leaves:
            node = entry
            for key in leaf:
                node = node[key]
            ends[leaf] = _check_dist(p + "." + ".".join(map(str, leaf)), node)
        for j in (0, -1):
            parse_fault(_substitute(entry, {leaf: e[j] for leaf, e in ends.items()}), p, mission_kind)
    return [dict(e) for e in raw]


def draw_faults(draws: list, rng) -> list[dict]:
    """The faults one campaign member gets: per entry one uniform for ``probability``, then one draw per
    distribution leaf (sorted key order; uniform: ``rng.uniform(lo, hi)``, choice: ``rng.integers``),
    drawn whether or not the fault is kept so that the stream consumed per member is fixed.

    Parameters
    ----------
    draws : list of dict
        The checked ``fault_draws`` (:func:`validate_draws`).
    rng : numpy.random.Generator
        The member's fault-draw generator.

    Returns
    -------
    list of dict
        The ``faults:`` entries of the member (for :func:`parse_faults`).
    """
    out = []
    for entry in draws:
        keep = rng.uniform() < float(entry.get("probability", 1.0))
        picks = {}
        for leaf in _leaves(entry):
            node = entry
            for key in leaf:
                node = node[key]
            kind, arg = next(iter(node.items()))
            if kind == "uniform":
                picks[leaf] = float(rng.uniform(float(arg[0]), float(arg[1])))
            else:
                picks[leaf] = arg[int(rng.integers(len(arg)))]
        if keep:
            out.append(_substitute(entry, picks))
    return out
