"""Wind: uniform wind plus a layer of Dryden turbulence (paper section 6.2).

The paper (section 6.2) flies case 2 first in a uniform lateral wind W_z = 1 m/s and
then through "a layer of turbulence between the altitude of 200-250 m", without
saying which turbulence model.  MODEL_NOTES ("Disturbances, noise, dispersions")
fixes it: the Dryden model of MIL-F-8785C, low-altitude form.  This module gives
:class:`WindBlock`, a periodic block in the sense of :mod:`ltv_plant.block`, whose
output is the wind velocity in the LOCAL frame (Y up, X along the launch direction,
Z to the right; not ENU) = uniform wind + turbulence gated by the layer.

MIL-F-8785C low-altitude model (h < 1000 ft), h in FEET, W20 = wind speed at 20 ft
(15 / 30 / 45 kt for light / moderate / severe turbulence)::

    L_w = h,            L_u = L_v = h / (0.177 + 0.000823 h)^1.2
    sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4

Feet appear only inside :func:`dryden_low_altitude`; everything it returns, and
everything else in this module, is SI.  The altitude entering the formulas is
clamped below at ``WindParams.min_altitude_m`` (10 ft, the lower limit MIL-F-8785C
and its common implementations use, so that L_w = h never reaches 0) and above at
1000 ft, the top of the low-altitude model.  At 1000 ft the low-altitude formulas
give L_u = L_v = L_w = 1000 ft and sigma_u = sigma_v = sigma_w, the values where
the specification joins its medium/high-altitude model; that model (L = 1750 ft,
sigma from the probability-of-exceedance table) is NOT implemented, so a layer
set above 1000 ft keeps the 1000-ft values.  The paper's layer, 200-250 m =
656-820 ft, lies inside the low-altitude model.

Simplifications (each chosen here, not in the paper):

* First-order filters on all three axes.  In MIL-F-8785C the Dryden u spectrum
  is first order, Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2),
  whose autocorrelation is exactly sigma_u^2 exp(-xi / L_u); the v and w spectra
  are second order, (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2, with
  autocorrelation sigma^2 exp(-xi/L) (1 - xi/(2L)).  Following MODEL_NOTES all
  three axes here use the first-order (Markov) form with the specification's
  sigma and L: same intensity and scale length, less power at high frequency
  for v and w.
* Exact discretisation.  Frozen-field (Taylor) hypothesis: xi = V t, so the
  correlation time is tau = L / V.  The first-order Markov process sampled every
  T is exactly the AR(1) recursion z <- a z + sqrt(1 - a^2) nu with a = exp(-T/tau),
  nu ~ N(0, 1); it keeps unit variance at every step for any T / tau.  The
  Euler form of MODEL_NOTES, x <- (1 - T/tau) x + sigma sqrt(2T/tau) nu, has
  stationary variance sigma^2 / (1 - T/(2 tau)) (biased by T/(2 tau)) and is
  unstable for T > 2 tau; it is not used.
* Normalised filter state.  The state holds the unit-variance processes
  (z_u, z_v, z_w); the turbulence is (sigma_u z_u, sigma_v z_v, sigma_w z_w) with
  sigma evaluated at the current altitude.  For a constant altitude this is the
  same process as x <- a x + sigma sqrt(1 - a^2) nu; when the altitude changes
  it gives exactly the specification's sigma(h) at every step instead of
  lagging behind it by tau.
* Stationary start (``WindParams.start_stationary``, default True).  The
  turbulence field exists before the vehicle arrives, so the first step sets
  z = nu (a sample of the stationary distribution) instead of decaying from
  z = 0, which would give only sigma sqrt(1 - exp(-2t/tau)) after t seconds
  (tau is 20-60 s in the layer at the paper's speeds, comparable to the time
  to reach it).  With ``start_stationary=False`` the state starts at zero.
* Airspeed floor.  tau = L / V fails at hover (V -> 0: tau -> infinity, the
  turbulence freezes; the frozen-field hypothesis itself needs V much larger
  than the gusts).  V is replaced by max(V, ``airspeed_floor_mps``), default
  5 m/s, so that at hover the vehicle still sees the field evolve with time
  constant L / 5 m/s.
* Axes.  The Dryden u axis is along the mean wind / flight path, v lateral,
  w vertical.  The vehicle flies mostly vertically and the paper's wind is
  lateral, so the axes are mapped fixed to the local frame: u -> local X
  (launch direction), w -> local Y (up), v -> local Z (right).  The mapping does
  not follow the velocity direction (a simplification).
* Gate.  The turbulence is added only while layer_bottom <= altitude <=
  layer_top (``turbulence_layer_m``, inclusive), and is exactly zero outside;
  the edges are sharp (a step in the wind, as the paper's "layer" suggests).
  Outside the layer the filter state KEEPS EVOLVING (same recursion, same
  draws), so that on every entry the vehicle meets a stationary, continuous
  field rather than a reset one.

Random numbers.  With turbulence enabled, every step draws exactly three
standard normals, ``rng.standard_normal(3)`` -> (nu_u, nu_v, nu_w) in that
order, whether or not the vehicle is in the layer and whatever the state, so
that the random stream consumed does not depend on the trajectory.  With
turbulence disabled nothing is drawn (the wind is the uniform wind) and
``rng`` may be None.  The block never creates a generator.

Timing.  The output of ``step(t, ...)`` is the wind for the period starting at
t, computed from the updated state: it already depends on this step's draws,
and the first output of a stationary start is a stationary sample.  The
airspeed input is the vehicle's speed relative to the air known at t (the
previous plant output), which breaks the algebraic loop wind -> airspeed.

Batch form.  When ``inputs.altitude_m`` is a numpy array of shape (N,), the
state fields are arrays of shape (N,) (see :meth:`WindBlock.initial_batch_state`)
and ``rng`` is a sequence of N generators (or their
:class:`ltv_plant.draws.MemberDraws`, from :meth:`WindBlock.member_draws`), member i
draws its three normals from its own generator and every member's result is bit-identical to a scalar run
with that generator: the filter coefficients (pow, exp, expm1, sqrt) are
computed member by member with the same scalar function, and the remaining
arithmetic (+, *, which IEEE 754 rounds identically in Python and numpy) is
written in the same order on arrays.  Vector outputs are tuples of three
leaves (floats, or (N,) arrays in batch), like the plant's vectors.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, NamedTuple, Sequence

import numpy as np

from .block import Block
from .draws import BLOCK_STEPS, MemberDraws
from .faults import FaultSchedule, gust_velocity

TURBULENCE_DRAWS_PER_STEP = 3
"""Standard normals drawn by one step of the turbulence: nu_u, nu_v, nu_w."""


def draw_turbulence(rng, size: int) -> np.ndarray:
    """``size`` standard normals of the turbulence, in stream order (module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        The turbulence's generator.
    size : int
        How many numbers (:data:`TURBULENCE_DRAWS_PER_STEP` per step).

    Returns
    -------
    numpy.ndarray, shape (size,)
    """
    return rng.standard_normal(size)


def fill_turbulence(generators: Sequence[Any], out: np.ndarray) -> None:
    """:func:`draw_turbulence` of each generator written into its row of ``out`` (N, size), in place
    (:data:`ltv_plant.draws.Fill`).

    Parameters
    ----------
    generators : sequence of numpy.random.Generator
        One generator per member.
    out : numpy.ndarray, shape (N, size)
        Receives the numbers, row i from ``generators[i]``.
    """
    for g, row in zip(generators, out):
        g.standard_normal(out=row)

FOOT_M = 0.3048
"""One international foot in metres (exact)."""

KNOT_MPS = 1852.0 / 3600.0
"""One knot in metres per second (exact)."""

class TurbulenceIntensity(StrEnum):
    """The MIL-F-8785C turbulence intensities a scenario's ``environment.turbulence_intensity`` names."""

    LIGHT = "light"
    MODERATE = "moderate"
    SEVERE = "severe"


W20_KNOTS = {TurbulenceIntensity.LIGHT: 15.0, TurbulenceIntensity.MODERATE: 30.0, TurbulenceIntensity.SEVERE: 45.0}
"""MIL-F-8785C wind speed at 20 ft, by turbulence intensity [kt]."""

LOW_ALTITUDE_CEILING_FT = 1000.0
"""Top of the MIL-F-8785C low-altitude turbulence model [ft]."""


@dataclass(frozen=True)
class WindParams:
    """Wind of a scenario (paper section 6.2; MODEL_NOTES "Disturbances, noise, dispersions").

    Attributes
    ----------
    uniform_mps:
        Uniform wind velocity (x, y, z) in the LOCAL frame [m/s].  The paper's
        lateral wind is (0, 0, 1).
    turbulence_enabled:
        Add Dryden turbulence inside ``turbulence_layer_m``.
    turbulence_intensity:
        A :class:`TurbulenceIntensity`, light, moderate or severe: W20 = 15 / 30 / 45 kt (MIL-F-8785C).
    turbulence_layer_m:
        (bottom, top) altitude of the turbulence layer [m], inclusive; the paper
        uses 200-250 m.
    airspeed_floor_mps:
        Lower bound on the airspeed used for tau = L / V [m/s].  The frozen-field
        correlation time tau = L/V fails at hover (V -> 0).
    min_altitude_m:
        Lower bound on the altitude used in the Dryden scale lengths and
        intensities [m]; default 10 ft as in MIL-F-8785C implementations
        (L_w = h would otherwise vanish at the ground).
    start_stationary:
        Draw the first filter state from the stationary distribution (True) or
        start it at zero (False); see the module docstring.
    """

    uniform_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turbulence_enabled: bool = False
    turbulence_intensity: TurbulenceIntensity = TurbulenceIntensity.LIGHT
    turbulence_layer_m: tuple[float, float] = (200.0, 250.0)
    airspeed_floor_mps: float = 5.0
    min_altitude_m: float = 10.0 * FOOT_M
    start_stationary: bool = True

    def __post_init__(self):
        if len(self.uniform_mps) != 3:
            raise ValueError("uniform_mps must have three components (local x, y, z)")
        if self.turbulence_intensity not in W20_KNOTS:
            raise ValueError(f"turbulence_intensity must be one of {[i.value for i in TurbulenceIntensity]}")
        bottom, top = self.turbulence_layer_m
        if not bottom <= top:
            raise ValueError("turbulence_layer_m must be (bottom, top) with bottom <= top")
        if not self.airspeed_floor_mps > 0.0:
            raise ValueError("airspeed_floor_mps must be positive")
        if not self.min_altitude_m > 0.0:
            raise ValueError("min_altitude_m must be positive")

    @property
    def w20_mps(self) -> float:
        """Wind speed at 20 ft of the chosen intensity [m/s]."""
        return W20_KNOTS[self.turbulence_intensity] * KNOT_MPS


class DrydenScales(NamedTuple):
    """MIL-F-8785C low-altitude scale lengths [m] and intensities [m/s]."""

    length_u_m: float
    length_v_m: float
    length_w_m: float
    sigma_u_mps: float
    sigma_v_mps: float
    sigma_w_mps: float


def _dryden_feet(altitude_m: float, min_altitude_m: float) -> tuple[float, float, float]:
    """(L_u = L_v [m], L_w [m], sigma_u / sigma_w) at an altitude; feet only inside."""
    h_ft = (altitude_m if altitude_m > min_altitude_m else min_altitude_m) / FOOT_M
    if h_ft > LOW_ALTITUDE_CEILING_FT:
        h_ft = LOW_ALTITUDE_CEILING_FT
    base = 0.177 + 0.000823 * h_ft
    length_uv_ft = h_ft / math.pow(base, 1.2)
    return length_uv_ft * FOOT_M, h_ft * FOOT_M, 1.0 / math.pow(base, 0.4)


def dryden_low_altitude(altitude_m: float, w20_mps: float, min_altitude_m: float = 10.0 * FOOT_M) -> DrydenScales:
    """Scale lengths and intensities of the MIL-F-8785C low-altitude Dryden model.

    L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, sigma_w = 0.1 W20,
    sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, h in feet, clamped to
    [min_altitude_m, 1000 ft].  Inputs and outputs in SI.

    Parameters
    ----------
    altitude_m : float
        Altitude above the ground [m].
    w20_mps : float
        Wind speed at 20 ft [m/s] (:data:`W20_KNOTS` by intensity).
    min_altitude_m : float
        The altitude below which the scales are those of ``min_altitude_m`` [m] (default 10 ft).

    Returns
    -------
    DrydenScales
        L_u, L_v, L_w [m] and sigma_u, sigma_v, sigma_w [m/s].
    """
    length_uv_m, length_w_m, ratio = _dryden_feet(float(altitude_m), float(min_altitude_m))
    sigma_w = 0.1 * w20_mps
    return DrydenScales(length_uv_m, length_uv_m, length_w_m, sigma_w * ratio, sigma_w * ratio, sigma_w)


class WindInputs(NamedTuple):
    """Inputs of :class:`WindBlock` (floats, or (N,) arrays in batch)."""

    altitude_m: Any  # local y [m]
    airspeed_mps: Any  # |V - W|, the vehicle's speed relative to the air [m/s]
    faults: Any = None  # the fault Activity of the tick (ltv_plant.faults): discrete gusts


class DrydenState(NamedTuple):
    """Unit-variance Dryden filter states (floats, or (N,) arrays in batch).

    z_u, z_v, z_w are the normalised first-order Markov processes of the
    longitudinal (local X), lateral (local Z) and vertical (local Y) components;
    ``initialised`` is False until the first step of a stationary start.
    """

    z_u: Any
    z_v: Any
    z_w: Any
    initialised: Any


class WindOutput(NamedTuple):
    """Wind of one period, LOCAL frame (tuples of floats, or of (N,) arrays in batch)."""

    velocity_local_mps: tuple  # uniform + turbulence, (x, y, z) [m/s]
    turbulence_local_mps: tuple  # turbulence alone, (x, y, z) [m/s]
    turbulence_active: Any  # turbulence enabled and altitude inside the layer


@dataclass(frozen=True)
class WindBlock(Block):
    """Uniform wind plus gated Dryden turbulence, a periodic block (paper 6.2, MIL-F-8785C).

    ``WindBlock(params, period_s)``; inputs :class:`WindInputs`, state
    :class:`DrydenState`, output :class:`WindOutput`.  See the module docstring
    for the model, the random draws and the batch form.
    """

    params: WindParams = WindParams()
    period_s: float = 0.02
    name: str = "wind"
    faults: FaultSchedule = FaultSchedule()
    _sigma_w_mps: float = field(init=False, repr=False)
    _calm: WindOutput = field(init=False, repr=False)

    def __post_init__(self):
        if not self.period_s > 0.0:
            raise ValueError("period_s must be positive")
        ux, uy, uz = (float(v) for v in self.params.uniform_mps)
        object.__setattr__(self, "_sigma_w_mps", 0.1 * self.params.w20_mps)
        object.__setattr__(self, "_calm", WindOutput((ux, uy, uz), (0.0, 0.0, 0.0), False))

    # -- states ---------------------------------------------------------------------
    def initial_state(self) -> DrydenState:
        """Zero filter state; a stationary start is marked not yet initialised."""
        return DrydenState(0.0, 0.0, 0.0, not self.params.start_stationary)

    def initial_batch_state(self, n_members: int) -> DrydenState:
        """The initial state of ``n_members`` members for the batch engine.

        Parameters
        ----------
        n_members : int
            N, the number of members.

        Returns
        -------
        DrydenState
            Fields of shape (N,): zero filter states, not initialised for a stationary start.
        """
        zeros = np.zeros(n_members)
        return DrydenState(zeros, zeros.copy(), zeros.copy(),
                           np.full(n_members, not self.params.start_stationary))

    # -- model ----------------------------------------------------------------------
    def scales(self, altitude_m: float) -> DrydenScales:
        """Dryden scale lengths and intensities used at ``altitude_m``.

        Parameters
        ----------
        altitude_m : float
            Altitude above the ground [m].

        Returns
        -------
        DrydenScales
            :func:`dryden_low_altitude` with the block's W20 and least altitude.
        """
        return dryden_low_altitude(altitude_m, self.params.w20_mps, self.params.min_altitude_m)

    def coefficients(self, altitude_m: float, airspeed_mps: float) -> tuple[float, float, float, float, float, float]:
        """AR(1) coefficients of one step: (a_uv, b_uv, a_w, b_w, sigma_uv, sigma_w).

        tau = L / max(V, floor), a = exp(-T/tau), b = sqrt(1 - a^2) computed as
        sqrt(-expm1(-2T/tau)) (no cancellation when a is close to 1).

        Parameters
        ----------
        altitude_m : float
            Altitude above the ground [m].
        airspeed_mps : float
            The vehicle's speed relative to the air [m/s] (floored at ``airspeed_floor_mps``).

        Returns
        -------
        tuple of 6 float
            a_uv, b_uv, a_w, b_w (dimensionless), sigma_uv, sigma_w [m/s].
        """
        p = self.params
        length_uv_m, length_w_m, ratio = _dryden_feet(altitude_m, p.min_altitude_m)
        speed = airspeed_mps if airspeed_mps > p.airspeed_floor_mps else p.airspeed_floor_mps
        x_uv = self.period_s * speed / length_uv_m  # T / tau_uv
        x_w = self.period_s * speed / length_w_m  # T / tau_w
        return (
            math.exp(-x_uv), math.sqrt(-math.expm1(-2.0 * x_uv)),
            math.exp(-x_w), math.sqrt(-math.expm1(-2.0 * x_w)),
            self._sigma_w_mps * ratio, self._sigma_w_mps,
        )

    # -- step -----------------------------------------------------------------------
    def step(self, t: float, state: DrydenState, inputs: WindInputs, rng: Any = None) -> tuple[DrydenState, WindOutput]:
        """Advance one period.

        Parameters
        ----------
        t : float
            The time at the start of the period [s].
        state : DrydenState
            The filter state (fields (N,) arrays in a batch).
        inputs : WindInputs
            Altitude, airspeed and the tick's fault activity.
        rng : numpy.random.Generator, sequence of generators, MemberDraws or None
            The turbulence's generator (a batch: one per member, or their draws); None without
            turbulence.

        Returns
        -------
        tuple of (DrydenState, WindOutput)
            The new state and the wind of the period (LOCAL frame).  Active discrete gusts of the
            fault schedule (``inputs.faults``) are added after the turbulence
            (:func:`ltv_plant.faults.gust_velocity`).
        """
        state, out = self._step(t, state, inputs, rng)
        if self.faults and inputs.faults is not None:
            g = gust_velocity(self.faults, inputs.faults)
            if g is not None:
                v = out.velocity_local_mps
                out = out._replace(velocity_local_mps=(v[0] + g[0], v[1] + g[1], v[2] + g[2]))
        return state, out

    def member_draws(self, generators: Sequence[Any], block_steps: int = BLOCK_STEPS) -> MemberDraws | None:
        """The members' draws for the batch step (None without turbulence: nothing is drawn).

        Parameters
        ----------
        generators : sequence of numpy.random.Generator
            One turbulence generator per member.
        block_steps : int
            Steps drawn ahead per refill (:class:`ltv_plant.draws.MemberDraws`).

        Returns
        -------
        MemberDraws or None
        """
        if not self.params.turbulence_enabled:
            return None
        return MemberDraws(generators, TURBULENCE_DRAWS_PER_STEP, fill_turbulence, block_steps)

    def _step(self, t, state, inputs, rng):
        altitude = inputs.altitude_m
        if isinstance(altitude, np.ndarray) and altitude.ndim > 0:
            return self._step_batch(state, inputs, rng)
        if not self.params.turbulence_enabled:
            return state, self._calm
        nu_u, nu_v, nu_w = draw_turbulence(rng, TURBULENCE_DRAWS_PER_STEP).tolist()
        a_uv, b_uv, a_w, b_w, sigma_uv, sigma_w = self.coefficients(altitude, inputs.airspeed_mps)
        if state.initialised:
            z_u = a_uv * state.z_u + b_uv * nu_u
            z_v = a_uv * state.z_v + b_uv * nu_v
            z_w = a_w * state.z_w + b_w * nu_w
        else:
            z_u, z_v, z_w = nu_u, nu_v, nu_w
        new_state = DrydenState(z_u, z_v, z_w, True)
        bottom, top = self.params.turbulence_layer_m
        if not bottom <= altitude <= top:
            return new_state, self._calm
        tx, ty, tz = sigma_uv * z_u, sigma_w * z_w, sigma_uv * z_v  # u -> X, w -> Y, v -> Z
        ux, uy, uz = self._calm.velocity_local_mps
        return new_state, WindOutput((ux + tx, uy + ty, uz + tz), (tx, ty, tz), True)

    def _step_batch(self, state: DrydenState, inputs: WindInputs, rngs: Sequence[Any] | None):
        altitude = np.asarray(inputs.altitude_m, dtype=float)
        n = altitude.shape[0]
        airspeed = np.broadcast_to(np.asarray(inputs.airspeed_mps, dtype=float), (n,))
        ux, uy, uz = self._calm.velocity_local_mps
        if not self.params.turbulence_enabled:
            zeros = np.zeros(n)
            out = WindOutput((np.full(n, ux), np.full(n, uy), np.full(n, uz)),
                             (zeros, zeros.copy(), zeros.copy()), np.zeros(n, dtype=bool))
            return state, out
        if rngs is None or len(rngs) != n:
            raise ValueError(f"batch step needs a sequence of {n} generators, one per member")
        draws = rngs if isinstance(rngs, MemberDraws) else self.member_draws(rngs, block_steps=1)
        nu_u, nu_v, nu_w = draws.next()  # (3, N)
        coeffs = np.array([self.coefficients(h, v) for h, v in zip(altitude.tolist(), airspeed.tolist())])
        a_uv, b_uv, a_w, b_w, sigma_uv, sigma_w = coeffs.T
        initialised = np.broadcast_to(np.asarray(state.initialised, dtype=bool), (n,))
        z_u = np.where(initialised, a_uv * state.z_u + b_uv * nu_u, nu_u)
        z_v = np.where(initialised, a_uv * state.z_v + b_uv * nu_v, nu_v)
        z_w = np.where(initialised, a_w * state.z_w + b_w * nu_w, nu_w)
        new_state = DrydenState(z_u, z_v, z_w, np.ones(n, dtype=bool))
        bottom, top = self.params.turbulence_layer_m
        active = (bottom <= altitude) & (altitude <= top)
        tx = np.where(active, sigma_uv * z_u, 0.0)
        ty = np.where(active, sigma_w * z_w, 0.0)
        tz = np.where(active, sigma_uv * z_v, 0.0)
        velocity = (np.where(active, ux + tx, ux), np.where(active, uy + ty, uy), np.where(active, uz + tz, uz))
        out = WindOutput(velocity, (tx, ty, tz), active)
        return new_state, out
