"""The values of the run's constants message (``ltv_msgs_py.contract.CONSTANTS``) for a scenario.

The plant publishes them once per run on the constants topic, and the in-process engine's recording
carries the same message: everything a GNC is designed from and needs to fly, so that a GNC reads
nothing but the contract.  The vehicle is the nominal one (:func:`ltv_assembly.build.nominal_model`:
what the GNC designer knows; a dispersed run's true vehicle differs by its dispersion).
"""
from __future__ import annotations

import math

from ltv_msgs_py.contract import CONSTANTS
from ltv_plant.constants import G0
from ltv_plant.mission import MissionKind

from .build import mission, nominal_model


def constants_values(cfg: dict, realtime: bool, gnc_timeout_s: float) -> tuple[float, ...]:
    """The CONSTANTS array of the validated scenario ``cfg`` (element order of the layout)."""
    model = nominal_model(cfg)
    veh, act = model.vehicle, model.actuators
    ms = mission(cfg)
    target_x, target_z = ms.target
    ic, r, run, s, rcs = cfg["initial"], cfg["rates"], cfg["run"], cfg["sensors"], cfg["rcs"]
    hover = veh.mass_initial_kg * model.gravity_mps2 / veh.thrust_max_n  # ltv_plant.plant.Plant.initial_state
    full, dry = veh.inertia_initial_kgm2, veh.inertia_final_kgm2
    values = {
        "stamp_s": 0.0, "realtime": 1.0 if realtime else 0.0, "gnc_timeout_s": gnc_timeout_s,
        "plant_hz": r["plant_hz"], "sensors_hz": r["sensors_hz"], "gnc_hz": r["gnc_hz"], "rcs_hz": r["rcs_hz"],
        "faults_published": 1.0 if cfg.get("faults") else 0.0,
        "target_published": 1.0 if cfg["mission"].get("retarget") else 0.0,
        "horizontal": 1.0 if ms.kind == MissionKind.HORIZONTAL else 0.0, "speed_mps": ms.speed_mps,
        "altitude_m": ms.altitude_m, "distance_m": ms.distance_m, "lateral_target_m": ms.lateral_target_m,
        "target_x_m": target_x, "target_z_m": target_z, "braking_altitude_m": ms.braking_altitude_m,
        "braking_speed_mps": ms.braking_speed_mps, "touchdown_arm_altitude_m": run["touchdown_arm_altitude_m"],
        "crash_speed_mps": run["crash_speed_mps"], "timeout_s": run["timeout_s"],
        **dict(zip(("initial_x_m", "initial_y_m", "initial_z_m"), ic["position_m"])),
        **dict(zip(("initial_vx_mps", "initial_vy_mps", "initial_vz_mps"), ic["velocity_mps"])),
        "initial_pitch_rad": math.radians(ic["pitch_deg"]), "initial_throttle": hover,
        "mass_initial_kg": veh.mass_initial_kg, "propellant_kg": veh.propellant_kg, "mass_dry_kg": veh.mass_dry_kg,
        "thrust_max_n": veh.thrust_max_n, "isp_s": veh.isp_s, "standard_gravity_mps2": G0,
        "mass_flow_max_kgps": veh.mass_flow_max_kgps, "gravity_mps2": model.gravity_mps2,
        "reference_length_m": veh.reference_length_m, "x_cm_initial_m": veh.x_cm_initial_m,
        "x_cm_final_m": veh.x_cm_final_m,
        **dict(zip(("inertia_x_initial_kgm2", "inertia_y_initial_kgm2", "inertia_z_initial_kgm2"), full)),
        **dict(zip(("inertia_x_final_kgm2", "inertia_y_final_kgm2", "inertia_z_final_kgm2"), dry)),
        "diameter_m": veh.diameter_m, "focus_offset_m": veh.focus_offset_m, "rcs_thrust_n": veh.rcs_thrust_n,
        "tau_throttle_s": act.tau_throttle_s, "throttle_min": act.throttle_min, "throttle_max": act.throttle_max,
        "tau_gimbal_n_s": act.tau_gimbal_n_s, "tau_gimbal_m_s": act.tau_gimbal_m_s,
        "gimbal_max_rad": act.gimbal_max_rad, "gimbal_rate_max_radps": act.gimbal_rate_max_radps,
        "rcs_gain": rcs["gain"], "rcs_tau_s": rcs["tau_s"], "rcs_u_on": rcs["u_on"], "rcs_u_off": rcs["u_off"],
        "sensor_noise": 1.0 if s["enabled"] else 0.0, "attitude_noise_rad": math.radians(s["attitude_noise_deg"]),
        "position_noise_m": s["position_noise_m"], "rate_noise_radps": s["rate_noise_radps"],
        "accel_noise_mps2": s["accel_noise_mps2"],
    }
    if set(values) != set(CONSTANTS.names()):  # the layout and this table are edited together
        raise AssertionError(f"constants: {sorted(set(values) ^ set(CONSTANTS.names()))} differ from the layout")
    return tuple(float(values[n]) for n in CONSTANTS.names())
