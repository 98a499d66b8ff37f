"""The mission planner (:mod:`ltv_gnc.planner`) on a scenario, and the check every flying command makes.

``ltv run``, ``ltv mc`` and ``ltv envelope`` call :func:`check` before anything flies; with
``mission.guidance: capability`` (the default) a mission the planner refuses raises
:class:`MissionRefused` (a :class:`ScenarioError` the command line tells apart: exit 3,
``ExitCode.REFUSED``; the message names the limiting quantity, no run folder), unless
``force`` is given.
"""
from __future__ import annotations

from ltv_gnc.guidance import GuidanceKind
from ltv_gnc.planner import Plan, plan_mission

from .build import build
from .scenario import ScenarioError


class MissionRefused(ScenarioError):
    """The planner predicts that the vehicle cannot fly the mission (exit 3, ExitCode.REFUSED, unless --force)."""


def plan(cfg: dict, trace: list | None = None) -> Plan:
    """The plan of a validated scenario configuration, for the nominal vehicle (an ``optimal`` mission: its
    capability guidance's, which it flies up to the descent); ``trace`` receives the planner's steps.
    """
    system, _ = build(cfg, cfg["run"]["seed"], disperse=False)
    ic, run = cfg["initial"], cfg["run"]
    return plan_mission(planned_guidance(system), ic["position_m"], ic["velocity_mps"], run["timeout_s"],
                        run["crash_speed_mps"], run["touchdown_arm_altitude_m"], trace=trace)


def planned_guidance(system):
    """The guidance the planner flies: the scenario's, the capability one of an ``optimal`` mission."""
    g = system.gnc.guidance
    return getattr(g, "capability", g)


def diverts(cfg: dict) -> list:
    """The planner's verdict on each ``mission.retarget`` event, for the capability and the optimal
    guidance (:func:`ltv_gnc.divert_plan.plan_diverts`); empty without retargets.
    """
    from ltv_gnc.divert_plan import plan_diverts
    from ltv_gnc.guidance import Guidance

    system, _ = build(cfg, cfg["run"]["seed"], disperse=False)
    if not system.retargets:
        return []
    guidance = planned_guidance(system)
    if guidance.mission.guidance != GuidanceKind.CAPABILITY:  # the verdicts are the capability and optimal guidances'
        from dataclasses import replace

        capability = replace(guidance.mission, guidance=GuidanceKind.CAPABILITY.value)
        guidance = Guidance(guidance.model, capability, guidance.gains, guidance.period_s)
    trace: list = []
    ic, run = cfg["initial"], cfg["run"]
    p = plan_mission(guidance, ic["position_m"], ic["velocity_mps"], run["timeout_s"], run["crash_speed_mps"],
                     run["touchdown_arm_altitude_m"], trace=trace)
    return plan_diverts(guidance, system.retargets.events, p, trace)


def gated(cfg: dict) -> bool:
    """Whether a mission the planner refuses is refused before flying: ``mission.guidance: capability``
    (the default) or ``optimal`` (which flies the capability guidance up to the descent).  ``paper`` and
    ``shaped`` missions are planned too (the planner runs the scenario's own guidance) but fly whatever the
    verdict: they reproduce the paper and its failures on purpose.
    """
    return cfg["mission"].get("guidance") in (GuidanceKind.CAPABILITY, GuidanceKind.OPTIMAL)


def check(cfg: dict, force: bool = False) -> Plan:
    """Plan ``cfg`` (the guidance it flies); raise :class:`MissionRefused` if it is beyond the vehicle,
    the mission is :func:`gated` and ``force`` is false.
    """
    p = plan(cfg)
    if not p.feasible and gated(cfg) and not force:
        raise MissionRefused(f"{cfg.get('source') or cfg['name']}: mission refused by the planner "
                             f"(limiting: {p.limiting}): {p.reason}; --force flies it anyway")
    return p


def verdict_line(cfg: dict, p: Plan, force: bool = False) -> str:
    """The one line ``ltv run`` prints about the plan of the mission it flies."""
    if gated(cfg):
        what = ("plan (the capability guidance up to the optimal descent, which ltv plan --optimal plans)"
                if cfg["mission"].get("guidance") == GuidanceKind.OPTIMAL else "plan")
        return f"{what}: {'feasible' if p.feasible else 'REFUSED (--force)'}: {p.reason}"
    return (f"plan ({p.guidance} guidance, not checked before flying): "
            f"{'predicts a landing' if p.feasible else 'predicts NO landing'}: {p.reason}")


def vehicle_check(cfg: dict, force: bool = False) -> None:
    """The envelope's check: the sweep varies the mission, so only a vehicle that never lifts off is
    refused before flying: full thrust at most its dry weight (T0 <= m_dry g).  A vehicle heavier than
    its thrust at the start burns on the pad until it is lighter, then flies (ltv_gnc.planner).
    """
    from .build import nominal_model

    model = nominal_model(cfg)
    veh, act = model.vehicle, model.actuators
    lift = veh.thrust_max_n * act.throttle_max / veh.mass_dry_kg - model.gravity_mps2
    if lift <= 0.0 and not force:
        raise MissionRefused(f"{cfg.get('source') or cfg['name']}: vehicle refused by the planner (limiting: lift-off "
                             f"thrust): full thrust gives T0/m - g = {lift:.2f} m/s^2 with all the propellant burnt "
                             f"({veh.mass_dry_kg:g} kg): it never lifts off; --force sweeps it anyway")
