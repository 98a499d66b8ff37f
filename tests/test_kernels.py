"""The compiled kernels of the model (ltv_plant.jit) give the bits of the Python they compile.

Independent truth: CPython's interpreter running the same source.  Each kernel's compiled
result is compared bit for bit (float.hex) with its ``py_func`` (the source interpreted, its
callees compiled) over random states and inputs, and a whole short flight is compared with
the one flown with ``LTV_JIT=0`` (every kernel interpreted) in a fresh process."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ltv_gnc.trim import solve_trim_of
from ltv_plant import dynamics as D
from ltv_plant.aero import sphere_cd
from ltv_plant.atmosphere import density_viscosity
from ltv_plant.jit import ENABLED

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(not ENABLED, reason="numba absent or LTV_JIT=0: nothing is compiled")


def _hex(values) -> list[str]:
    return [float(v).hex() for v in np.ravel(np.asarray(values, dtype=float))]


def _random_case(rng):
    th = rng.uniform(0.0, math.pi)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    q = (*(axis * math.sin(th / 2)), math.cos(th / 2))
    x = np.array((*rng.normal(0, 50, 3), *rng.normal(0, 15, 3), *q, *rng.normal(0, 0.5, 3),
                  rng.uniform(29.0, 101.0), rng.uniform(-0.1, 1.1), *rng.normal(0, 0.1, 2)))
    x[1] = abs(x[1])
    p = D.model_params(D.PlantModel())
    u = D.unfaulted_inputs(p, rng.uniform(-0.2, 1.2), *rng.normal(0, 0.2, 3), *rng.normal(0, 5, 3))
    if rng.random() < 0.5:  # engine/TVC faults
        u[D.U_THRUST_SCALE], u[D.U_BIAS_N], u[D.U_RATE_M] = rng.uniform(0, 1), rng.normal(0, 0.05), 0.3
        u[D.U_HOLD_N] = float(rng.random() < 0.5)
    return x, u, p


def test_model_functions_compiled_equal_interpreted():
    rng = np.random.default_rng(7)
    for _ in range(400):
        h, re = rng.uniform(-100.0, 3000.0), 10.0 ** rng.uniform(-1.0, 7.0)
        assert _hex(density_viscosity(h)) == _hex(density_viscosity.py_func(h))
        assert _hex([sphere_cd(re)]) == _hex([sphere_cd.py_func(re)])
        x, u, p = _random_case(rng)
        assert _hex(D.loads_of(x, u, p)) == _hex(D.loads_of.py_func(x, u, p))
        free, floor = float(rng.random() < 0.8), (-math.inf if rng.random() < 0.7 else p[D.P_M_ON])
        assert _hex(D.derivatives_of(x, u, p, free, floor)) == _hex(D.derivatives_of.py_func(x, u, p, free, floor))
        assert _hex(D.rk4(x, u, p, free, floor, 0.01)) == _hex(D.rk4.py_func(x, u, p, free, floor, 0.01))


def test_period_step_compiled_equals_interpreted_through_burnout_and_touchdown():
    """States near the dry mass (burnout split) and just above the ground, falling (touchdown)."""
    rng = np.random.default_rng(11)
    p = D.model_params(D.PlantModel())
    landed = burnt = 0
    for i in range(300):
        x, u, _ = _random_case(rng)
        if i % 3 == 0:
            x[D.MASS] = p[D.P_M_DRY] + rng.uniform(0.0, 0.05)
            u[D.U_THROTTLE] = x[D.IDX["throttle"]] = 1.0
        if i % 3 == 1:
            x[D.Y], x[D.VY] = rng.uniform(0.0, 0.3), -rng.uniform(0.5, 20.0)
        args = (bool(rng.random() < 0.2), bool(rng.random() < 0.8), math.nan, 1.5, u, p, 0.02, 2, 1.0)
        a, b = D.period_step(x.copy(), *args), D.period_step.py_func(x.copy(), *args)
        assert _hex(a[0]) == _hex(b[0]) and _hex(a[1:]) == _hex(b[1:])
        landed += a[3]
        burnt += not math.isnan(a[4])
    assert landed > 20 and burnt > 10, (landed, burnt)  # both branches were exercised


def test_trim_compiled_equals_interpreted():
    rng = np.random.default_rng(3)
    p = D.model_params(D.PlantModel())
    for _ in range(100):
        args = (p, rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(0, 2500), rng.uniform(35, 100), False,
                0.0, 0.0, 0.0, 1e-10, 30)
        a, b = solve_trim_of(*args), solve_trim_of.py_func(*args)
        assert _hex(a[:5]) == _hex(b[:5]) and a[5:] == b[5:]


def test_guidance_compiled_equals_interpreted_in_every_mode_and_phase():
    """The guidance kernel (phase manager, references, trim, law (17)-(21)) on random estimates and
    states, for the three guidance modes, both mission kinds and every phase."""
    from ltv_gnc import guidance as G

    rng = np.random.default_rng(11)
    model = D.PlantModel()
    p = D.model_params(model)
    for mode in ("capability", "paper", "shaped"):
        for kind in ("vertical", "horizontal"):
            ms = G.Mission(kind=kind, guidance=mode, distance_m=50.0 if kind == "horizontal" else 0.0,
                           altitude_m=40.0, lateral_target_m=2.0, vertical_reference_accel_mps2=2.0)
            gp = G.guidance_params(G.Guidance(model, ms, signal_limit_vertical=0.5 * (mode == "shaped")))
            for _ in range(60):
                x = _random_case(rng)[0]
                nav = np.concatenate((x[:13],))
                nav[1] = rng.uniform(-0.5, 60.0)
                g = np.array([float(rng.integers(0, 5)), *rng.normal(0, 5, 2), float(rng.integers(0, 2)),
                              rng.uniform(40, 100), rng.uniform(0, 1), *rng.normal(0, 30, 3), rng.normal(0, 5),
                              *rng.normal(0, 2, 2), float(rng.integers(0, 2)), 0.7, 0.7, 0.5, 0.0, 1.5, 1.0, 3.0])
                ga, gb, oa, ob = g.copy(), g.copy(), np.empty(G.N_GUIDANCE_OUT), np.empty(G.N_GUIDANCE_OUT)
                G.guidance_step_of(gp, p, ga, nav, oa)
                G.guidance_step_of.py_func(gp, p, gb, nav, ob)
                assert _hex(ga) == _hex(gb) and _hex(oa) == _hex(ob), (mode, kind, g)


def test_navigation_compiled_equals_interpreted_with_and_without_a_position():
    from ltv_gnc import navigation as N

    rng = np.random.default_rng(5)
    nav = N.Navigator()
    params = (*nav.gain, nav.period_s, nav.gravity_mps2)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        meas = np.concatenate((q, rng.normal(0, 15, 3), rng.normal(0, 50, 3)))
        s0 = np.concatenate((rng.normal(0, 50, 3), rng.normal(0, 10, 3), rng.normal(0, 5, 3), [float(rng.integers(0, 2))]))
        has = bool(rng.integers(0, 2))
        a, b = s0.copy(), s0.copy()
        N.navigation_step_of(params, a, meas, has)
        N.navigation_step_of.py_func(params, b, meas, has)
        assert _hex(a) == _hex(b)


FLIGHT = """
import json, sys
from ltv_assembly.scenario import load
from ltv_assembly.build import build
from ltv_engines.inprocess import fly
cfg = load(sys.argv[1], {"run": {"timeout_s": 6.0}, "sensors": {"enabled": True}})
system, rngs = build(cfg, 5)
r = fly(system, rngs)
print(json.dumps([float(v).hex() for v in r.plant_state.x] + [float(r.history[:, 1:].sum()).hex()]))
"""


def test_a_flight_with_every_kernel_interpreted_has_the_same_bits():
    """A 6 s noisy case 1 flight (300 ticks) with LTV_JIT=0 (no kernel compiled) and compiled."""
    out = {}
    for jit in ("1", "0"):
        env = {**os.environ, "LTV_JIT": jit}
        proc = subprocess.run([sys.executable, "-c", FLIGHT, str(ROOT / "scenarios" / "case1.yaml")], env=env,
                              capture_output=True, text=True, timeout=300, cwd=ROOT)
        assert proc.returncode == 0, proc.stderr
        out[jit] = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["1"] == out["0"]


PLAN = """
import json, sys
from ltv_assembly.scenario import load
from ltv_assembly.planning import plan
p = plan(load(sys.argv[1]))
before = "numba" in sys.modules
from ltv_assembly.build import build
system, _ = build(load(sys.argv[1]))
system.gnc.prepare()  # the kernels compiled (loaded): the same plan from them
q = plan(load(sys.argv[1]))
print(json.dumps([before, "numba" in sys.modules, p == q, p.feasible]))
"""


def test_the_planner_runs_without_numba_and_plans_the_same_with_it():
    """The CLI's pre-flight plan runs the guidance kernels interpreted until they are loaded (no numba
    import in `ltv plan`); compiled, the plan is the same, field for field."""
    proc = subprocess.run([sys.executable, "-c", PLAN, str(ROOT / "scenarios" / "case2.yaml")], capture_output=True,
                          text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    before, after, same, feasible = json.loads(proc.stdout.strip().splitlines()[-1])
    assert not before and after and same and feasible


CTRL_C = """
import os, signal, sys, threading
from ltv_assembly.scenario import load
from ltv_assembly.build import build
from ltv_engines.inprocess import fly
cfg = load(sys.argv[1])  # case 2: a flight of over a second here, every timer fires inside it
aborted = 0
for i in range(12):
    system, rngs = build(cfg)
    system.plant.prepare(); system.gnc.prepare()
    timer = threading.Timer(0.02 + 0.017 * i, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    r = fly(system, rngs)
    timer.join()
    aborted += r.aborted
    assert r.aborted and len(r.history) > 0, (i, r.aborted)
print("aborted", aborted)
"""


def test_ctrl_c_inside_the_kernels_ends_the_flight_cleanly():
    """SIGINT at arbitrary moments of in-process flights (most land inside compiled kernels): each
    flight returns aborted with its history, never a SystemError (numba turns a KeyboardInterrupt
    raised inside its call into one); the engine takes Ctrl-C at the next tick."""
    proc = subprocess.run([sys.executable, "-c", CTRL_C, str(ROOT / "scenarios" / "case2.yaml")],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip().splitlines()[-1] == "aborted 12"


def test_a_borrowed_array_is_the_callers_memory_and_anything_else_passes_through():
    """ltv_plant.jit.borrowed: interpreted, the array itself; compiled, the same data, shape and
    strides (writes through its views reach the caller's array), no copy; a tuple or a number as it is."""
    from ltv_plant import jit

    a = np.zeros((4, 3))
    assert jit.borrowed(a) is a and jit.borrowed(2.5) == 2.5
    D.unfaulted_inputs(D.model_params(D.PlantModel()), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # compile the kernels

    def write_rows(rows, column, offsets):
        borrowed_rows, offsets = jit.borrowed(rows), jit.borrowed(offsets)
        owned = np.empty(rows.shape[1])
        scratch = jit.borrowed(owned)
        for j in range(borrowed_rows.shape[0]):
            row = borrowed_rows[j]  # a view of a borrowed array
            for i in range(row.shape[0]):
                scratch[i] = j + offsets[i]
            row[column] = scratch[column]
        jit.keep_alive(owned)
        return borrowed_rows.shape[0] * 10 + borrowed_rows.strides[0] // 8

    compiled = jit._numba.njit(nogil=True)(write_rows)
    b = np.zeros((5, 3))
    assert compiled(b, 1, (0.5, 0.25, 0.125)) == 5 * 10 + 3
    assert b[:, 1].tolist() == [0.25, 1.25, 2.25, 3.25, 4.25] and not b[:, 0].any() and not b[:, 2].any()
    strided = np.zeros((6, 3))[::2]  # a view with strides of its own
    assert compiled(strided, 2, (0.0, 0.0, 1.0)) == 3 * 10 + 6
    assert strided[:, 2].tolist() == [1.0, 2.0, 3.0]


def test_a_kernel_recompiles_when_a_file_it_inlines_from_changes(tmp_path):
    """numba keys a cached kernel on its own file only; the model's kernels are keyed on their
    package's files too (ltv_plant.jit.package_stamp), so a changed leaf in another file is seen by
    the cached kernel that inlines it (two fresh processes, the second after the leaf changed)."""
    (tmp_path / "ltvcache_leaf.py").write_text(
        "from ltv_plant.jit import kernel\n\n\n@kernel(inline=True)\ndef leaf(x):\n    return x + 1.0\n")
    (tmp_path / "ltvcache_top.py").write_text(
        "from ltv_plant.jit import kernel\nfrom ltvcache_leaf import leaf\n\n\n"
        "@kernel\ndef top(x):\n    return 2.0 * leaf(x)\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]), LTV_JIT="1")
    env.pop("NUMBA_CACHE_DIR", None)
    probe = ("import ltvcache_top as m; print(m.top(1.0), "
             "type(m.top).__name__, bool(m.top.stats.cache_hits))")

    def run():
        out = subprocess.run([sys.executable, "-c", probe], env=env, cwd=tmp_path, capture_output=True, text=True,
                             timeout=120)
        assert out.returncode == 0, out.stderr
        return out.stdout.split()

    assert run() == ["4.0", "CPUDispatcher", "False"]  # compiled, written to the cache
    assert run() == ["4.0", "CPUDispatcher", "True"]  # loaded from it
    (tmp_path / "ltvcache_leaf.py").write_text(
        "from ltv_plant.jit import kernel\n\n\n@kernel(inline=True)\ndef leaf(x):\n    return x + 2.0\n")
    assert run() == ["6.0", "CPUDispatcher", "False"]  # the leaf changed: compiled again, not the stale 4.0
