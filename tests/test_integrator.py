"""The fixed-step RK4 integrator and the choice of the plant step (dt = 0.01 s).

* rk4_step against closed forms: Simpson's rule on a quadrature, the RK4
  stability polynomial on the harmonic oscillator;
* observed order of convergence on a smooth 20 s powered, drag-on, 3D flight
  segment of the full plant (constant commands, no events), against a very fine
  reference;
* at the default step (2 RK4 substeps per 0.02 s period) the position error over
  that segment, printed for the README (run with ``pytest -s``).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ltv_plant.dynamics import IDX, Controls, PlantModel, derivatives
from ltv_plant.integrator import rk4_step
from ltv_plant.plant import InitialConditions, Plant


def test_rk4_on_a_quadrature_is_simpsons_rule():
    """For y' = g(t), s = (t, y), one RK4 step is Simpson's rule: exact for a cubic g (y quartic),
    and for g = 5 t^4 the error per step is h^5 * g_tttt / 2880 = h^5 / 24 exactly."""
    h, n = 0.25, 8
    cubic = lambda s: (1.0, 4 * s[0] ** 3 - 3 * s[0] ** 2 + 2 * s[0] - 1)  # noqa: E731
    quartic = lambda s: (1.0, 5 * s[0] ** 4)  # noqa: E731
    a, b = (0.0, 0.0), (0.0, 0.0)
    for _ in range(n):
        a, b = rk4_step(cubic, a, h), rk4_step(quartic, b, h)
    t = n * h
    assert a == pytest.approx((t, t**4 - t**3 + t**2 - t), abs=1e-13)
    assert b[1] - t**5 == pytest.approx(n * h**5 / 24.0, rel=1e-9)


def test_rk4_on_the_harmonic_oscillator_is_its_stability_polynomial():
    """x'' = -x over one period: z = x + i x' rotates as exp(-i t); RK4 multiplies it by
    R(-ih) = 1 - ih - h^2/2 + ih^3/6 + h^4/24 per step, so the error is |R^n - 1|, fourth order."""
    f = lambda s: (s[1], -s[0])  # noqa: E731
    errors = []
    for n in (20, 40, 80, 160):
        h = 2.0 * math.pi / n
        s = (1.0, 0.0)
        for _ in range(n):
            s = rk4_step(f, s, h)
        zh = -1j * h
        expect = (1 + zh + zh**2 / 2 + zh**3 / 6 + zh**4 / 24) ** n
        assert abs(complex(s[0], s[1]) - expect) < 1e-13
        errors.append(abs(expect - 1.0))
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:])]
    assert all(3.9 < p < 4.1 for p in orders), orders


# --------------------------------------------------------------------------- the plant segment

# A 20 s powered climb: throttle 0.83 (above the hover trim 0.817, the vehicle accelerates up and
# loses ~9 kg), nose 0.1 deg off the vertical, constant small gimbal commands in both channels,
# a constant lateral wind, the static aero instability slowly tilting it: speed stays below
# 25 m/s (Re < 1e6, no Cd clamp), mass above dry, no touchdown -- a smooth ODE.
CONTROLS = Controls(0.83, 1e-5, -1e-5, 0.0, 0.0, 0.0, 0.2)
MODEL = PlantModel()
SEGMENT_S = 20.0


def _x0():
    th = math.radians(89.9)
    return (0.0, 50.0, 0.0, 0.1, 3.0, 0.0, 0.0, 0.0, math.sin(th / 2), math.cos(th / 2),
            0.0, 0.0, 0.0, 100.0, 0.83, 0.0, 0.0)


def _integrate(h, t_end=SEGMENT_S, watch=False):
    f = lambda s: derivatives(s, CONTROLS, MODEL)  # noqa: E731
    n = round(t_end / h)
    assert abs(n * h - t_end) < 1e-12
    s = _x0()
    max_re = 0.0
    for _ in range(n):
        s = rk4_step(f, s, h)
        if watch:
            vr = math.sqrt(s[3] ** 2 + s[4] ** 2 + (s[5] - CONTROLS.wind_z) ** 2)
            max_re = max(max_re, 1.225 * vr * 0.6 / 1.789e-5)  # sea-level bound on rho/mu
    return s, max_re


@pytest.fixture(scope="module")
def reference():
    ref, max_re = _integrate(SEGMENT_S / 8000, watch=True)  # h = 0.0025 s
    assert max_re < 1e6  # never at the Cd clamp
    assert ref[IDX["y"]] > 100.0 and ref[IDX["mass"]] > 85.0
    return ref


def _pos_err(a, b):
    return math.sqrt(sum((a[i] - b[i]) ** 2 for i in range(3)))


def test_rk4_fourth_order_on_a_powered_drag_on_segment(reference):
    hs = (0.08, 0.04, 0.02)
    errs = [_pos_err(_integrate(h)[0], reference) for h in hs]
    orders = [math.log2(a / b) for a, b in zip(errs, errs[1:])]
    print("\n  RK4 on the 20 s powered segment, position error vs h = 0.0025 s reference:")
    for h, e in zip(hs, errs):
        print(f"    h = {h:5.3f} s   |dr| = {e:.3e} m")
    print("    observed orders: " + ", ".join(f"{p:.2f}" for p in orders))
    assert all(3.7 < p < 4.3 for p in orders), orders
    # the segment is genuinely three-dimensional and rotating
    assert abs(reference[IDX["x"]]) > 1.0 and abs(reference[IDX["z"]]) > 1.0
    assert max(abs(reference[IDX[k]]) for k in ("p", "q", "r")) > 0.01


def test_default_step_error_over_the_segment_is_far_below_a_millimetre(reference):
    """The plant as configured (0.02 s period, 2 RK4 substeps: dt = 0.01 s) vs the reference."""
    results = {}
    for substeps in (1, 2):
        plant = Plant(MODEL, InitialConditions(), period_s=0.02, substeps=substeps)
        state = plant.initial_state()._replace(x=_x0(), armed=True)
        while state.t < SEGMENT_S - 1e-9:
            state, _ = plant.step(state.t, state, CONTROLS)
        assert not state.landed
        x = state.x
        results[substeps] = (
            _pos_err(x, reference),
            math.sqrt(sum((x[i] - reference[i]) ** 2 for i in range(3, 6))),
            max(abs(x[i] - reference[i]) for i in range(6, 10)),
        )
    print("\n  plant period 0.02 s over the 20 s powered segment, error vs reference:")
    for n, (ep, ev, eq) in results.items():
        print(f"    {n} substep(s) (dt = {0.02 / n:.3f} s): position {ep:.2e} m, velocity {ev:.2e} m/s, "
              f"quaternion {eq:.2e}")
    ep, ev, eq = results[2]
    assert ep < 1e-3  # the requirement: well below 1 mm
    assert ep < 1e-6  # measured ~1e-9 m: six orders of margin
    assert ev < 1e-6 and eq < 1e-8
    assert results[1][0] > 4.0 * ep  # halving the step does reduce the error (not round-off bound)


def test_closed_loop_case1_is_converged_at_the_default_step():
    """The representative flight (case 1, closed loop, GNC at 50 Hz, PWPF roll): 2 substeps
    (dt = 0.01 s) against 4 (dt = 0.005 s) -- same commands at every tick, trajectories equal."""
    from ltv_assembly.build import build
    from ltv_engines.inprocess import fly
    from ltv_assembly.scenario import load

    runs = {}
    for substeps in (2, 4):
        cfg = load(Path(__file__).resolve().parents[1] / "scenarios" / "case1.yaml",
                   {"rates": {"integrator_substeps": substeps}})
        system, rngs = build(cfg)
        runs[substeps] = fly(system, rngs)
    a, b = runs[2], runs[4]
    ta, tb = a.plant_state.touchdown, b.plant_state.touchdown
    assert ta is not None and tb is not None
    n = min(len(a.history), len(b.history))
    assert abs(len(a.history) - len(b.history)) <= 1
    dpos = float(np.abs(a.history[:n, 1:4] - b.history[:n, 1:4]).max())
    dt_td = abs(ta.time_s - tb.time_s)
    dv_td = abs(ta.state[IDX["vy"]] - tb.state[IDX["vy"]])
    print(f"\n  case 1 closed loop, dt 0.01 vs 0.005 s: max position difference {dpos:.1e} m, "
          f"touchdown time {dt_td:.1e} s, touchdown speed {dv_td:.1e} m/s (T = {ta.time_s:.3f} s)")
    assert dpos < 1e-4
    assert dt_td < 1e-5
    assert dv_td < 1e-4
