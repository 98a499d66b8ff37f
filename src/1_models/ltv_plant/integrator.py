"""Fixed-step classical Runge-Kutta (RK4) on tuples of floats or arrays."""
from __future__ import annotations


def rk4_step(f, s, h):
    """One RK4 step of ds/dt = f(s) with step h; ``s`` is a tuple of components."""
    k1 = f(s)
    k2 = f(tuple(a + 0.5 * h * b for a, b in zip(s, k1)))
    k3 = f(tuple(a + 0.5 * h * b for a, b in zip(s, k2)))
    k4 = f(tuple(a + h * b for a, b in zip(s, k3)))
    h6 = h / 6.0
    return tuple(a + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4))
