"""The yardstick of a flight's descent: the propellant it used beside the convex optimum from the same state.

Whichever GNC flies, the run summary gives the propellant used from the **start of the descent**
(the first GNC tick of the reference phase's DESCENT, :mod:`ltv_gnc.reference_phase`: the true state
at that instant, never the GNC's own phase) to touchdown, beside the least propellant that lands from
that true state -- position, velocity and mass -- at rest on the final target
(:func:`ltv_gnc.optimal.solve_descent`, minimum fuel, drag neglected), and their ratio.

The optimum's limits are :func:`descent_limits`: those of ``ltv plan --optimal`` and of the ``optimal``
guidance (the true vehicle's thrust, specific impulse and dry mass; the throttle range with its
margin; the pointing cone, the glide slope and the speed bound of
:class:`ltv_gnc.optimal.DescentLimits`; the mission's propellant reserve).  A flight may use less than
this optimum (ratio below 1) by leaving those bounds (a throttle in the margin, a steeper or faster
descent); drag, which the optimum neglects, costs a GNC a few percent.

The optimum is a pure function of the start state and the limits: the same bits in any process, after
any other solves, in a forked campaign worker.  Two GNCs flying the same member share the start
instant but not always the start state: with sensor noise a GNC may enter its own descent a tick
before the reference phase does, and from that tick its commands are its own (the ``optimal``
guidance's solve against ``capability``'s descent), so their optima then differ a little (up to 1e-5 of it).
"""
from __future__ import annotations

import math

from ltv_plant.dynamics import MASS, POSITION, VELOCITY, PlantModel, Y

from .optimal import DescentError, DescentLimits, DescentMode, solve_descent

THROTTLE_MARGIN = 0.1
"""Share of T0 kept free at each end of the throttle range in the optimum's thrust bounds (the default of
:meth:`ltv_gnc.optimal.DescentLimits.from_vehicle`): the tracking loops' authority."""
NODES = 30
"""Nodes of the optimum's discretisation."""


def descent_limits(model: PlantModel, reserve_kg: float, throttle_margin: float = THROTTLE_MARGIN) -> DescentLimits:
    """The bounds of the convex descent for ``model``'s vehicle and actuators.

    Parameters
    ----------
    model : PlantModel
        The vehicle (thrust T0, specific impulse, dry mass), its throttle range and gravity.
    reserve_kg : float
        The propellant that must be left at touchdown [kg] (``mission.propellant_reserve_kg``).
    throttle_margin : float
        Share of T0 kept free at each end of the throttle range.

    Returns
    -------
    DescentLimits
    """
    return DescentLimits.from_vehicle(model.vehicle, model.actuators, throttle_margin=throttle_margin,
                                      reserve_kg=reserve_kg, gravity_mps2=model.gravity_mps2)


def descent_yardstick(model: PlantModel, reserve_kg: float, descent_start, target_xz,
                      touchdown_mass_kg: float | None) -> dict:
    """The summary's descent figures of a flight.

    Parameters
    ----------
    model : PlantModel
        The true vehicle (:func:`descent_limits`).
    reserve_kg : float
        The mission's propellant reserve [kg].
    descent_start : sequence of float or None
        ``(t, *x)``: the time [s] and the plant's true state vector at the start of the descent
        (:attr:`ltv_gnc.reference_phase.ReferenceState.descent_start`); None when the reference phase
        never reached the descent.
    target_xz : (float, float)
        The final landing target (x, z) in the local frame [m] (the ground, y = 0).
    touchdown_mass_kg : float or None
        The true mass at touchdown [kg]; None for a flight that did not land.

    Returns
    -------
    dict
        ``descent_start_s``, ``descent_propellant_kg`` (null if the flight did not land),
        ``optimal_descent_propellant_kg`` (null where no final time lands from that state),
        ``descent_propellant_ratio`` (flown over optimal) and ``descent_yardstick``: the start state,
        the optimum's flight time, limiting constraints and ``trajectory`` (its nodes: the flight's time,
        position and thrust magnitude), and ``reason`` (why a figure is null).
    """
    out = {"descent_start_s": None, "descent_propellant_kg": None, "optimal_descent_propellant_kg": None,
           "descent_propellant_ratio": None}
    if descent_start is None:
        out["descent_yardstick"] = {"reason": "the reference phase never reached the descent"}
        return out
    t0, x = float(descent_start[0]), [float(v) for v in descent_start[1:]]
    mass0 = x[MASS]
    reasons = []
    detail = {"position_m": x[POSITION], "velocity_mps": x[VELOCITY], "mass_kg": mass0,
              "target_m": [float(target_xz[0]), 0.0, float(target_xz[1])], "tf_s": None, "limiting": None,
              "trajectory": None}
    out["descent_start_s"] = t0
    if touchdown_mass_kg is not None:
        out["descent_propellant_kg"] = mass0 - float(touchdown_mass_kg)
    else:
        reasons.append("the flight did not land")
    try:
        try:
            limits = descent_limits(model, reserve_kg)
        except ValueError as exc:  # e.g. a dispersed vehicle with no dry mass left
            raise DescentError(f"the vehicle has no descent limits: {exc}") from None
        if not mass0 > limits.final_mass_min_kg:
            raise DescentError(f"the mass at the start of the descent ({mass0:.3f} kg) is not above the dry mass "
                               f"plus the reserve ({limits.final_mass_min_kg:g} kg)")
        if x[Y] < 0.0:
            raise DescentError(f"the start of the descent is below the ground (y = {x[Y]:.3f} m)")
        sol = solve_descent(x[POSITION], x[VELOCITY], mass0, detail["target_m"], limits, nodes=NODES,
                            mode=DescentMode.MIN_FUEL)
    except DescentError as exc:
        reasons.append(f"no optimum: {exc}")
    else:
        out["optimal_descent_propellant_kg"] = sol.propellant_kg
        detail["tf_s"], detail["limiting"] = sol.tf_s, [str(lim) for lim in sol.limiting]
        r = sol.positions_m
        detail["trajectory"] = {"t_s": (t0 + sol.times_s).tolist(), "x_m": r[:, 0].tolist(), "y_m": r[:, 1].tolist(),
                                "z_m": r[:, 2].tolist(), "thrust_n": sol.thrust_magnitude_n.tolist()}
        flown = out["descent_propellant_kg"]
        if flown is not None and sol.propellant_kg > 0.0 and math.isfinite(flown):
            out["descent_propellant_ratio"] = flown / sol.propellant_kg
    detail["reason"] = "; ".join(reasons) or None
    out["descent_yardstick"] = detail
    return out
