"""The plant block: 6DOF flight model, pad, touchdown (paper section 2).

One call of :meth:`Plant.step` advances one plant period with ``substeps``
fixed RK4 steps of the equations in :mod:`ltv_plant.dynamics`, holding the
controls, the thruster states and the wind constant over the period.

Ground model: the vehicle rests on the pad (no translation or rotation, the
pad takes the weight) until the net vertical force would lift it.  Touchdown
detection is armed once the vehicle has climbed above ``touchdown_arm_altitude_m``;
when an armed vehicle crosses y = 0 inside an RK4 step, the crossing instant is
found on the cubic Hermite interpolant of y(t) (end values and slopes of the
step) and the touchdown state is interpolated there; the plant then freezes.
Before arming, a vehicle that sinks to y = 0 comes to rest on the pad.
Burnout (the mass reaching the dry mass) inside an RK4 step splits that step at
the cut-off instant, so no more propellant than was loaded is burnt and
``fuel_out_time_s`` is the cut-off instant, not the end of the step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .dynamics import IDX, N_STATE, STATE_FIELDS, Controls, PlantModel, derivatives, loads
from .integrator import rk4_step
from .ops import SCALAR, ops_for
from .quaternion import from_pitch

Y, VX, VY, VZ, MASS = IDX["y"], IDX["vx"], IDX["vy"], IDX["vz"], IDX["mass"]


class Touchdown(NamedTuple):
    time_s: float
    state: tuple  # interpolated full state at y = 0


class PlantState(NamedTuple):
    t: float
    x: tuple  # continuous state, STATE_FIELDS order
    on_pad: bool
    armed: bool
    landed: bool
    fuel_out_time_s: float  # nan while propellant remains
    touchdown: Touchdown | None


class PlantOutput(NamedTuple):
    t: float
    x: tuple
    specific_force_body: tuple
    accel_local: tuple
    thrust_n: float
    landed: bool
    touchdown: Touchdown | None


@dataclass(frozen=True)
class InitialConditions:
    """Start of both scenarios (section 5.2): y0 = 0.1 m, Vy0 = 0.1 m/s, theta0 = 90 deg."""

    position_m: tuple = (0.0, 0.1, 0.0)
    velocity_mps: tuple = (0.0, 0.1, 0.0)
    pitch_deg: float = 90.0
    throttle: float | None = None  # None: the hover trim m g / T0 (the engine is already running)


@dataclass(frozen=True)
class Plant:
    """Periodic block around the flight model.

    Batch form: when the vehicle parameters of ``model`` are (N,) arrays (one value
    per member, e.g. the dispersed mass) or ``initial_state(members=N)`` is asked
    for, every leaf of the state -- the 17 components of ``x``, ``t``, the flags
    ``on_pad``, ``armed``, ``landed`` and ``fuel_out_time_s`` -- is an (N,) array
    and ``touchdown`` is always a :class:`Touchdown` whose ``time_s`` is NaN for the
    members still flying (its ``state`` is then ``x``).  The same equations run on
    the arrays; the branches of the scalar step (pad, burnout split, touchdown
    interpolation, sinking onto the pad) become masks, and a landed member is
    frozen.  Each member gives the bits of a scalar step with its own parameters.
    """

    model: PlantModel = PlantModel()
    initial: InitialConditions = InitialConditions()
    period_s: float = 0.02
    substeps: int = 2
    touchdown_arm_altitude_m: float = 1.0
    name: str = "plant"

    @property
    def dt_s(self) -> float:
        return self.period_s / self.substeps

    def initial_state(self, members: int | None = None) -> PlantState:
        """The start state; ``members=N`` (or array vehicle parameters) gives the batch form."""
        veh = self.model.vehicle
        ic = self.initial
        q = from_pitch(math.radians(ic.pitch_deg))
        m0 = veh.mass_initial_kg
        throttle = ic.throttle if ic.throttle is not None else m0 * self.model.gravity_mps2 / veh.thrust_max_n
        x = (*map(float, ic.position_m), *map(float, ic.velocity_mps), *q, 0.0, 0.0, 0.0, m0, throttle, 0.0, 0.0)
        on_pad = ic.position_m[1] <= 0.0
        armed = ic.position_m[1] > self.touchdown_arm_altitude_m
        if members is None:
            members = _batch_size(veh)
        if members is None:
            return PlantState(0.0, x, on_pad, armed, False, math.nan, None)
        n = members

        def full(v, dtype=float):
            return np.array(np.broadcast_to(np.asarray(v, dtype=dtype), (n,)))

        xb = tuple(full(v) for v in x)
        return PlantState(full(0.0), xb, full(on_pad, bool), full(armed, bool), full(False, bool),
                          full(math.nan), Touchdown(full(math.nan), xb))

    def output(self, state: PlantState, u: Controls) -> PlantOutput:
        ops = ops_for(state.x[0])
        _, _, _, sf, acc, _, _, thrust = loads(state.x, u, self.model, ops)
        stopped = ops.lor(state.landed, state.on_pad)
        if ops.any(stopped):
            acc = tuple(ops.where(stopped, 0.0 * a, a) for a in acc)
        return PlantOutput(state.t, state.x, sf, acc, thrust, state.landed, state.touchdown)

    def step(self, t: float, state: PlantState, u: Controls, rng=None) -> tuple[PlantState, PlantOutput]:
        """Advance one period; returns the new state and the output at the new time."""
        ops = ops_for(state.x[0])
        if not ops.is_batch and state.landed:
            new = state._replace(t=t + self.period_s)
            return new, self.output(new, u)
        model, h = self.model, self.dt_s
        where, land, lor, lnot = ops.where, ops.land, ops.lor, ops.lnot
        x, on_pad, armed, landed = state.x, state.on_pad, state.armed, state.landed
        fuel_out = state.fuel_out_time_s
        t_td = state.touchdown.time_s if ops.is_batch else math.nan
        tk = t
        m_dry = model.vehicle.mass_dry_kg
        for _ in range(self.substeps):
            flying = lnot(landed)
            if ops.any(on_pad):
                ay = loads(x, u, model, ops)[4][1]
                on_pad = land(on_pad, lnot(ay > 0.0))
            free = where(on_pad, 0.0, 1.0)
            f = lambda s: derivatives(s, u, model, ops, free)  # noqa: E731
            x_new = rk4_step(f, x, h)
            burn = land(flying, land(x[MASS] > m_dry, m_dry >= x_new[MASS]))
            if ops.any(burn):
                # Burnout inside this step: the thrust switches off at mass = dry, a discontinuity
                # that RK4 stages cannot straddle (they would burn up to ~mdot*h more propellant
                # than was loaded, and date the burnout to the end of the step).  Split the step
                # at the cut-off instant extrapolated from the mass flow at the start of the step
                # (exact at constant throttle): burn up to it (every stage burning, even the last
                # one that lands on the dry mass), set the mass to dry, coast the rest of the step.
                mdot = -f(x)[MASS]
                burning = mdot > 0.0
                frac = where(burning, ops.minimum(1.0, (x[MASS] - m_dry) / where(burning, mdot * h, 1.0)), 1.0)
                m_on = ops.nextafter(m_dry, math.inf)
                x_b = rk4_step(lambda s: f((*s[:MASS], ops.maximum(s[MASS], m_on), *s[MASS + 1:])), x, frac * h)
                x_s = rk4_step(f, (*x_b[:MASS], m_dry, *x_b[MASS + 1:]), (1.0 - frac) * h)
                x_new = tuple(where(burn, a, b) for a, b in zip(x_s, x_new))
                fuel_out = where(land(burn, ops.isnan(fuel_out)), tk + frac * h, fuel_out)
            fuel_out = where(land(flying, land(ops.isnan(fuel_out), x_new[MASS] <= m_dry)), tk + h, fuel_out)
            down = land(flying, x_new[Y] <= 0.0)
            touch = land(down, armed)
            if ops.any(touch):
                frac = _hermite_root(x[Y], x[VY], x_new[Y], x_new[VY], h, ops=ops)
                xt = _interpolate(x, x_new, frac, h)
                if not ops.is_batch:
                    td = Touchdown(tk + frac * h, xt)
                    new = PlantState(td.time_s, xt, False, True, True, fuel_out, td)
                    return new, self.output(new, u)
                t_td = where(touch, tk + frac * h, t_td)
                x_new = tuple(where(touch, a, b) for a, b in zip(xt, x_new))
                on_pad = land(on_pad, lnot(touch))
                landed = lor(landed, touch)
            sink = land(down, lnot(armed))
            if ops.any(sink):  # sank back onto the pad before arming
                x_new = list(x_new)
                for i in (Y, VX, VY, VZ, IDX["p"], IDX["q"], IDX["r"]):
                    x_new[i] = where(sink, 0.0, x_new[i])
                x_new = tuple(x_new)
                on_pad = lor(on_pad, sink)
            armed = lor(armed, land(flying, x_new[Y] > self.touchdown_arm_altitude_m))
            if ops.is_batch:
                x = tuple(where(flying, a, b) for a, b in zip(x_new, x))
            else:
                x = x_new
            tk = tk + h
        if not ops.is_batch:
            new = PlantState(t + self.period_s, x, on_pad, armed, False, fuel_out, None)
            return new, self.output(new, u)
        t_new = where(landed, where(state.landed, state.t + self.period_s, t_td), t + self.period_s)
        new = PlantState(t_new, x, on_pad, armed, landed, fuel_out, Touchdown(t_td, x))
        return new, self.output(new, u)


def _batch_size(vehicle) -> int | None:
    """N when some vehicle parameter is an (N,) array (a stacked batch), else None."""
    for v in vars(vehicle).values():
        if isinstance(v, np.ndarray) and v.ndim > 0:
            return v.shape[0]
    return None


def _hermite(y0, v0, y1, v1, h, s):
    s2, s3 = s * s, s * s * s
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * v1


def _hermite_root(y0, v0, y1, v1, h, iterations=60, ops=SCALAR):
    """Fraction s in [0, 1] of the step where the cubic Hermite interpolant of y crosses 0 (bisection)."""
    lo, hi = 0.0 * y0, 0.0 * y0 + 1.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        above = _hermite(y0, v0, y1, v1, h, mid) > 0.0
        lo, hi = ops.where(above, mid, lo), ops.where(above, hi, mid)
    return 0.5 * (lo + hi)


def _interpolate(x0, x1, s, h):
    """State at fraction s of a step: Hermite for positions (with velocities as slopes), linear otherwise."""
    out = [a + s * (b - a) for a, b in zip(x0, x1)]
    for pos, vel in ((0, VX), (1, VY), (2, VZ)):
        out[pos] = _hermite(x0[pos], x0[vel], x1[pos], x1[vel], h, s)
    out[Y] = 0.0
    return tuple(out)


def state_dict(x) -> dict:
    """Name the components of a state tuple."""
    return dict(zip(STATE_FIELDS, x))
