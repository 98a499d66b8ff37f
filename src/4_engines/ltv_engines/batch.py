"""Batch engine: N members flown at once, with the block code of the single-run engines.

The members' blocks come from :func:`ltv_assembly.build.build` (one ``System`` and one set of
random generators per member, exactly as a single run gets them).  :func:`stack`
merges them into one ``System`` whose per-member numbers -- the dispersed vehicle
parameters, and for the envelope sweeps the mission's speed, altitude, distance,
braking altitude -- are (N,) arrays, and :func:`fly_batch` runs the loop of
that :func:`ltv_engines.inprocess.fly` runs, :func:`ltv_engines.tick.step_blocks`, on states whose
leaves are (N,) arrays: the same blocks in the same order at the same rates (plant output
-> wind -> sensors -> GNC -> RCS -> plant step).  There is no second copy of the physics or of the guidance law:
the sensors, the wind and the PWPF are written with :mod:`ltv_plant.ops` and evaluate on floats or on
member arrays; ``Plant.step``, ``Navigator.step`` and ``Guidance.step`` (phase manager, reference
shaping, the law (17)-(21) with its Newton trim) run their compiled scalar kernels
(:mod:`ltv_plant.jit`) member by member in a compiled loop.  The sensor and wind
blocks draw each member's numbers from that member's own generators, a block of ticks
ahead (:class:`ltv_plant.draws.MemberDraws`: the same numbers in the same order).

Bit-identity.  Member i of a batch gives the very bits of the scalar in-process engine
flown with the same scenario and seed (and so of the ROS engine): every operation is
either correctly rounded (+ - * / sqrt, the same in Python and numpy) or the same
numpy ufunc in both paths (exp, log, sin, cos, atan2: see :mod:`ltv_plant.ops`) or the same
compiled kernel (the plant, the navigation, the guidance and its trim: :mod:`ltv_plant.jit`), the
expressions are the same code in the same order, branches are per-member masks (in the ops
blocks) or per-member branches (in the kernels), and members never interact.  ``tests/test_batch.py``
asserts it on the touchdown and the whole final state.

A member stops where the scalar loop would ``break`` (touchdown, or t >= timeout); its
result is taken at that tick and it is dropped from the arrays (the batch shrinks, so
the envelope's short flights do not pay for the long ones).  Each member keeps a
decimated trajectory (t, x, y, z every ``trajectory_every`` ticks, plus its last tick)
for the trajectory-beam figures.
"""
from __future__ import annotations

import dataclasses
import functools
import threading
from dataclasses import dataclass, replace
from typing import Any, Callable, Sequence

import numpy as np

from ltv_assembly.build import System, build
from ltv_assembly.wiring import initial_controls
from ltv_gnc.guidance import GuidanceKind
from ltv_gnc.reference_phase import descent_start_of
from ltv_plant.dynamics import X, Y, Z
from ltv_plant.jit import chunk_bounds, member_threads, run_on_threads, using_member_threads
from ltv_plant.plant import PlantState, Touchdown

from .inprocess import FlightOutcome
from .tick import Held, Schedule, interrupt_at_tick_boundaries, step_blocks

TRAJECTORY_FIELDS = ("t", "x", "y", "z")


class StackError(ValueError):
    """Members that cannot share a batch (different blocks where only numbers may differ)."""


# ----------------------------------------------------------------------------- stacking

def _stack_dataclass(objs: Sequence[Any], what: str, allowed: set[str] | None = None):
    """One instance of the (frozen) dataclass of ``objs`` whose differing float fields are (N,) arrays."""
    first = objs[0]
    values = {}
    for f in dataclasses.fields(first):
        if not f.init:
            continue
        vals = [getattr(o, f.name) for o in objs]
        v0 = vals[0]
        if all(_same(v, v0) for v in vals[1:]):
            values[f.name] = v0
            continue
        if allowed is not None and f.name not in allowed:
            raise StackError(f"{what}.{f.name} differs between members; only {sorted(allowed)} may")
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            raise StackError(f"{what}.{f.name} differs between members and is not a number")
        values[f.name] = np.array(vals, dtype=float)
    return replace(first, **values)


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return False
    return type(a) is type(b) and a == b


def _same_block(blocks: Sequence[Any], what: str) -> Any:
    first = blocks[0]
    key = _block_key(first)
    for b in blocks[1:]:
        if _block_key(b) != key:
            raise StackError(f"the {what} block differs between members")
    return first


def _block_key(block):
    if dataclasses.is_dataclass(block):
        return block
    return (type(block), block.period_s, getattr(block, "params", None))  # PwpfModulator: a plain class


MISSION_VARIABLE = {"speed_mps", "altitude_m", "distance_m", "lateral_target_m", "braking_altitude_m",
                    "braking_speed_mps", "vertical_reference_accel_mps2", "horizontal_reference_accel_mps2",
                    "touchdown_altitude_m", "position_reference_speed_mps", "position_reference_accel_mps2",
                    "settle_speed_mps"}
VEHICLE_VARIABLE = {"cd_scale", "focus_offset_m", "mass_initial_kg", "inertia_scale"}


def stack(systems: Sequence[System]) -> System:
    """The batch System of ``systems``: dispersed vehicle numbers and mission numbers become (N,) arrays.

    Everything else (rates, actuators, gains, sensors, wind, RCS, navigation) must be
    the same for every member (:class:`StackError` otherwise).
    """
    if not systems:
        raise StackError("no members")
    s0 = systems[0]
    vehicle = _stack_dataclass([s.plant.model.vehicle for s in systems], "vehicle", VEHICLE_VARIABLE)
    model = replace(_same_block([replace(s.plant.model, vehicle=s0.plant.model.vehicle) for s in systems],
                                "plant model"), vehicle=vehicle)
    plant = replace(_same_block([replace(s.plant, model=s0.plant.model) for s in systems], "plant"), model=model)
    missions = [s.gnc.guidance.mission for s in systems]
    if len({m.kind for m in missions}) != 1:
        raise StackError("mission.kind differs between members: "
                         "fly vertical and horizontal missions in separate batches")
    mission = _stack_dataclass(missions, "mission", MISSION_VARIABLE)
    guidance = replace(_same_block([replace(s.gnc.guidance, mission=s0.gnc.guidance.mission) for s in systems],
                                   "guidance"), mission=mission)
    navigator = _same_block([s.gnc.navigator for s in systems], "navigation")
    gnc = replace(_same_block([replace(s.gnc, guidance=s0.gnc.guidance) for s in systems], "GNC"),
                  navigator=navigator, guidance=guidance)
    for name in ("navigation_mode", "crash_speed_mps"):
        if len({getattr(s, name) for s in systems}) != 1:
            raise StackError(f"{name} differs between members")
    timeouts = [s.timeout_s for s in systems]
    timeout = timeouts[0] if len(set(timeouts)) == 1 else np.array(timeouts, dtype=float)
    return System(plant, _same_block([s.wind for s in systems], "wind"),
                  _same_block([s.sensors for s in systems], "sensors"), gnc,
                  _same_block([s.rcs for s in systems], "RCS"), s0.navigation_mode, s0.dispersion, timeout,
                  s0.crash_speed_mps, mission)


def _take(tree, idx):
    """Select members ``idx`` in every (N,) leaf of a state/output tree."""
    if isinstance(tree, np.ndarray):
        return tree[idx] if tree.ndim > 0 else tree
    if isinstance(tree, tuple):
        vals = [_take(v, idx) for v in tree]
        return type(tree)(*vals) if hasattr(tree, "_fields") else tuple(vals)
    if isinstance(tree, list):
        return [tree[i] for i in idx.tolist()]
    return tree


def _take_params(obj, idx):
    """A dataclass (recursively) whose (N,) array fields keep the members ``idx``."""
    if isinstance(obj, np.ndarray):
        return obj[idx] if obj.ndim > 0 else obj
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        changes = {}
        for f in dataclasses.fields(obj):
            if not f.init:
                continue
            v = getattr(obj, f.name)
            nv = _take_params(v, idx)
            if nv is not v:
                changes[f.name] = nv
        return replace(obj, **changes) if changes else obj
    return obj


def _subset_system(system: System, idx) -> System:
    plant = _take_params(system.plant, idx)
    guidance = _take_params(system.gnc.guidance, idx)
    gnc = replace(system.gnc, guidance=guidance) if guidance is not system.gnc.guidance else system.gnc
    timeout = system.timeout_s[idx] if isinstance(system.timeout_s, np.ndarray) else system.timeout_s
    return replace(system, plant=plant, gnc=gnc, timeout_s=timeout, mission=guidance.mission)


# ----------------------------------------------------------------------------- flying

@dataclass
class MemberResult:
    """What one member's flight produced (the fields of a scalar FlightOutcome, plus its trajectory)."""

    plant_state: PlantState  # plain floats, as the scalar engine's
    max_accel_mps2: float
    final_phase: int
    trajectory: np.ndarray  # (n, 4): TRAJECTORY_FIELDS
    error: str | None = None  # the member's numbers stopped being finite (the scalar engine raises there)
    faults: list | None = None  # the summary's fault list (members with faults)
    descent_start: tuple | None = None  # (t, *x): the truth at the start of the descent (ltv_gnc.reference_phase)
    target: tuple | None = None  # the final landing target of a member with retargets
    retargets: list | None = None  # its retarget events and when each acted
    guidance: dict | None = None  # what its guidance reports (the optimal guidance's solves)

    @property
    def sim_time_s(self) -> float:
        td = self.plant_state.touchdown
        return td.time_s if td is not None else self.plant_state.t

    def flight_result(self, wall_time_s: float = 0.0) -> FlightOutcome:
        """The scalar engine's FlightOutcome (empty history) for :func:`ltv_engines.summary.summarise`."""
        return FlightOutcome(self.plant_state, np.zeros((0, 0)), self.max_accel_mps2, self.sim_time_s, wall_time_s,
                            False, self.final_phase, self.faults, self.descent_start, self.target, self.retargets,
                            self.guidance)


def _member_state(ps: PlantState, i: int) -> PlantState:
    x = tuple(float(v[i]) for v in ps.x)
    landed = bool(ps.landed[i])
    td = Touchdown(float(ps.touchdown.time_s[i]), x) if landed else None
    return PlantState(float(ps.t[i]), x, bool(ps.on_pad[i]), bool(ps.armed[i]), landed,
                      float(ps.fuel_out_time_s[i]), td)


SCALAR_BELOW = 16
"""Batches of fewer members fly one by one through the scalar loop.  A tick of the vectorised loop
pays a fixed Python and numpy overhead whatever the batch size, while a member costs a tick of the
scalar loop many times what it adds to a vectorised tick (docs/performance.md): below about this
size the scalar loop is the faster one, and little is lost either way near it.  Both give the same bits
(tests/test_batch.py compares them member by member, with this threshold set to 0)."""


MIN_MEMBERS_PER_GROUP = 250
"""A batch of at least twice this many members on several member threads flies as groups of
consecutive members, one thread each, their kernels on that thread alone: while one group's
compiled plant and guidance run (without the GIL), another group's Python and numpy blocks run,
so the blocks' fixed per-tick cost no longer waits for the kernels (docs/performance.md gives the
gain).  A smaller group would pay that fixed cost for too few members."""


def fly_batch(systems: Sequence[System], rngs: Sequence[dict], trajectory_every: int = 10,
              progress: Callable | None = None, trajectories: Sequence[bool] | None = None,
              threads: int | None = None) -> list[MemberResult]:
    """Fly the members (``systems[i]`` with generators ``rngs[i]``, from :func:`ltv_assembly.build.build`) at once.

    Returns one :class:`MemberResult` per member, in input order.  ``progress(t, active, total)``
    is called every 250 ticks (per member when they fly one by one: fewer than ``SCALAR_BELOW``
    members, or members with faults, retargets or the optimal guidance: :func:`one_by_one`).
    ``trajectories[i]`` False: member i keeps no trajectory (an empty one; a large campaign keeps only a
    few hundred); default: every member keeps its own.  ``threads``
    (default :func:`ltv_plant.jit.member_threads`, the CPUs this process may use): from
    2 x :data:`MIN_MEMBERS_PER_GROUP` members, that many groups of members on threads of their own;
    below, one group whose compiled plant and guidance spread the members over that many threads
    (:func:`ltv_plant.jit.over_member_chunks`).  The bits do not depend on it.
    """
    n_total = len(systems)
    if n_total == 0:
        return []
    if len(rngs) != n_total:
        raise ValueError("one generator set per member")
    want = np.ones(n_total, dtype=bool) if trajectories is None else np.array(trajectories, dtype=bool)
    if want.shape != (n_total,):
        raise ValueError("one trajectories flag per member")
    if n_total < SCALAR_BELOW or any(one_by_one(s) for s in systems):
        results = _fly_one_by_one(systems, rngs, trajectory_every, progress)  # the same bits, member by member
        for r, w in zip(results, want.tolist()):
            if not w:
                r.trajectory = np.zeros((0, 4))
        return results
    groups = max(1, min(member_threads() if threads is None else threads, n_total // MIN_MEMBERS_PER_GROUP))
    with interrupt_at_tick_boundaries() as check_interrupt:  # Ctrl-C between ticks
        if groups == 1:
            with using_member_threads(threads):
                return _fly_vectorised(systems, rngs, trajectory_every, progress, want, check_interrupt)
        return _fly_groups(systems, rngs, trajectory_every, progress, want, check_interrupt, groups)


def one_by_one(system: System) -> bool:
    """Whether a member flies through the scalar loop: faults (their code paths are scalar only), retargets,
    or the optimal guidance (each member solves its own descents in Python: ltv_gnc.optimal_guidance), or
    the flight sensors (their blocks and the navigation filter are scalar numpy code).
    """
    return (bool(system.faults) or bool(system.retargets) or system.mission.guidance == GuidanceKind.OPTIMAL
            or system.flight_sensors is not None)


def _fly_groups(systems, rngs, trajectory_every, progress, want, check_interrupt, groups: int) -> list[MemberResult]:
    """The members as ``groups`` groups of consecutive members, each flown on a thread of its own with
    its kernels on that thread alone (:data:`MIN_MEMBERS_PER_GROUP`); the results in input order.  A
    group that fails stops the others at their next tick and its error reaches the caller.
    """
    n_total = len(systems)
    bounds = chunk_bounds(n_total, groups)
    parts: list = [None] * groups
    failed = threading.Event()
    lock = threading.Lock()
    active = [bounds[g + 1] - bounds[g] for g in range(groups)]
    times = [0.0] * groups

    def check() -> None:
        check_interrupt()
        if failed.is_set():
            raise _GroupStopped

    def fly_group(g: int) -> None:
        lo, hi = bounds[g], bounds[g + 1]

        def report(t, n_active, _n):  # the campaign's progress: the slowest group's time, all groups' members
            with lock:
                times[g], active[g] = t, n_active
                progress(min(times), sum(active), n_total)

        try:
            with using_member_threads(1):
                parts[g] = _fly_vectorised(systems[lo:hi], rngs[lo:hi], trajectory_every,
                                           report if progress is not None else None, want[lo:hi], check)
        except _GroupStopped:
            pass  # another group failed: its error is the one raised
        except BaseException:
            failed.set()
            raise

    run_on_threads([functools.partial(fly_group, g) for g in range(groups)])
    return [r for part in parts for r in part]


class _GroupStopped(Exception):
    """Raised in a group of members when another group has failed."""


def _fly_vectorised(systems, rngs, trajectory_every, progress, want, check_interrupt) -> list[MemberResult]:
    """:func:`fly_batch` of at least ``SCALAR_BELOW`` members without faults, in this thread."""
    n_total = len(systems)
    system = stack(systems)
    base = system.plant.period_s
    schedule = Schedule.of(system)
    members = np.arange(n_total)
    # each member's numbers from its own generators, drawn a block of ticks ahead (ltv_plant.draws)
    rng_sens = system.sensors.member_draws([r["sensors"] for r in rngs])
    rng_wind = system.wind.member_draws([r["wind"] for r in rngs])

    def drop(keep, ps, out, held, controls, max_acc, system, members, rng_sens, rng_wind):
        """Keep only the members at positions ``keep`` (they never interact: the others' bits are unchanged)."""
        ps, out, held_t, controls, max_acc = _take((ps, out, held.as_tuple(), controls, max_acc), keep)
        return (ps, out, Held.from_tuple(held_t), controls, max_acc, _subset_system(system, keep), members[keep],
                rng_sens.take(keep) if rng_sens is not None else None,
                rng_wind.take(keep) if rng_wind is not None else None)

    with np.errstate(all="ignore"):  # (members that crash may produce inf/nan; they never touch the others)
        ps = system.plant.initial_state(members=n_total)
        held = Held(wind_state=system.wind.initial_batch_state(n_total),
                    gnc_state=system.gnc.initial_batch_state(n_total), rcs_state=system.rcs.initial_state(n_total),
                    phase_state=system.reference_phase.initial_batch_state(n_total))
        controls = initial_controls(ps.x)
        out = system.plant.output(ps, controls)
        max_acc = np.zeros(n_total)
        results: list[MemberResult | None] = [None] * n_total
        traj_rows: list[tuple] = []
        k = 0
        while True:
            check_interrupt()
            t = k * base
            controls = step_blocks(system, schedule, held, k, t, out, controls, rng_wind, rng_sens, np.sqrt)
            cmd = held.command
            if k % schedule.gnc == 0:
                bad = ~(np.isfinite(cmd.roll_cmd) & np.isfinite(cmd.throttle_cmd) & np.isfinite(cmd.gimbal_n_cmd)
                        & np.isfinite(cmd.gimbal_m_cmd))
                if bad.any():  # a diverged member: report it, fly the others on
                    for j in np.flatnonzero(bad).tolist():
                        results[int(members[j])] = MemberResult(_member_state(ps, j), float(max_acc[j]),
                                                                int(np.broadcast_to(cmd.phase, bad.shape)[j]),
                                                                np.zeros((0, 4)),
                                                                f"non-finite GNC command at t = {t:g} s",
                                                                descent_start=descent_start_of(held.phase_state, j))
                    if bad.all():
                        break
                    ps, out, held, controls, max_acc, system, members, rng_sens, rng_wind = drop(
                        np.flatnonzero(~bad), ps, out, held, controls, max_acc, system, members, rng_sens, rng_wind)
                    cmd = held.command
            x = out.x
            acc = out.accel_local
            a = np.sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2])
            max_acc = np.where(a > max_acc, a, max_acc)
            stop = out.landed | (t >= system.timeout_s)
            if k % trajectory_every == 0 or stop.any():
                rec = want[members] if k % trajectory_every == 0 else stop & want[members]
                if rec.any():
                    traj_rows.append((members[rec], t, x[X][rec], x[Y][rec], x[Z][rec]))
            if progress is not None and k % 250 == 0:
                progress(t, int(members.size), n_total)
            if stop.any():
                phase = np.broadcast_to(cmd.phase, stop.shape)
                for j in np.flatnonzero(stop).tolist():
                    results[int(members[j])] = MemberResult(_member_state(ps, j), float(max_acc[j]), int(phase[j]),
                                                            np.zeros((0, 4)),
                                                            descent_start=descent_start_of(held.phase_state, j))
                if stop.all():
                    break
                ps, out, held, controls, max_acc, system, members, rng_sens, rng_wind = drop(
                    np.flatnonzero(~stop), ps, out, held, controls, max_acc, system, members, rng_sens, rng_wind)
            ps, out = system.plant.step(t, ps, controls)
            k += 1
    _attach_trajectories(results, traj_rows, n_total)
    return results  # type: ignore[return-value]


def _attach_trajectories(results, rows, n_total) -> None:
    if not rows:  # every member keeps the empty trajectory it was created with
        return
    idx = np.concatenate([r[0] for r in rows])
    t = np.concatenate([np.full(r[0].shape, r[1]) for r in rows])
    xyz = [np.concatenate([r[i] for r in rows]) for i in (2, 3, 4)]
    order = np.argsort(idx, kind="stable")
    idx, t = idx[order], t[order]
    xyz = [v[order] for v in xyz]
    bounds = np.searchsorted(idx, np.arange(n_total + 1))
    for i in range(n_total):
        a, b = bounds[i], bounds[i + 1]
        tr = np.column_stack([t[a:b], xyz[0][a:b], xyz[1][a:b], xyz[2][a:b]])
        # the last tick may have been recorded twice (a decimation tick that is also the stop tick)
        if tr.shape[0] >= 2 and tr[-1, 0] == tr[-2, 0]:
            tr = tr[:-1]
        results[i].trajectory = tr


def _fly_one_by_one(systems, rngs, trajectory_every, progress) -> list[MemberResult]:
    """Members fly one by one through the scalar loop (:func:`ltv_engines.inprocess.fly`: the same
    blocks in the same order, so the same bits): small batches, and members with faults (the
    faults' code paths are scalar only).
    """
    from .inprocess import HISTORY_FIELDS, fly

    cols = [HISTORY_FIELDS.index(c) for c in TRAJECTORY_FIELDS]
    out = []
    for i, (s, r) in enumerate(zip(systems, rngs)):
        try:
            res = fly(s, r, record_every=trajectory_every)
        except (ValueError, FloatingPointError, OverflowError) as exc:  # a diverged member
            ps = s.plant.initial_state()
            out.append(MemberResult(ps, 0.0, 0, np.zeros((0, 4)), f"member failed: {exc}"))
            continue
        traj = res.history[:, cols] if res.history.size else np.zeros((0, 4))
        out.append(MemberResult(res.plant_state, res.max_accel_mps2, int(res.final_phase), traj, None, res.faults,
                                res.descent_start, res.target, res.retargets, res.guidance))
        if progress is not None:
            progress(res.sim_time_s, len(systems) - i - 1, len(systems))
    return out


def build_members(cfg: dict, seeds: Sequence[int], disperse: bool = True,
                  configs: Sequence[dict] | None = None) -> tuple[list[System], list[dict]]:
    """``build(cfg_i, seed_i, disperse)`` for each member (``configs`` overrides ``cfg`` per member)."""
    systems, rngs = [], []
    for i, seed in enumerate(seeds):
        s, r = build(configs[i] if configs is not None else cfg, seed, disperse=disperse)
        systems.append(s)
        rngs.append(r)
    return systems, rngs
