"""Turn a validated scenario configuration into blocks (the same for every engine)."""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from ltv_gnc.flight_navigation import FlightNavigator, aligned_start
from ltv_gnc.gains import Gains
from ltv_gnc.gnc import TRUTH_FED, Gnc
from ltv_gnc.guidance import Guidance, GuidanceKind, Mission
from ltv_gnc.navigation import Navigator
from ltv_gnc.optimal_guidance import OptimalGuidance
from ltv_gnc.reference_phase import ReferencePhase
from ltv_gnc.retarget import RetargetSchedule, parse_retargets
from ltv_plant.dynamics import POSITION, QUATERNION, VELOCITY, PlantModel
from ltv_plant.earth import Earth, EarthModel, LaunchSite, earth_rate_local, make_earth
from ltv_plant.environment import WindBlock, WindParams
from ltv_plant.faults import FaultSchedule, parse_faults
from ltv_plant.flight_sensors.suite import FlightSensorBlock
from ltv_plant.plant import InitialConditions, Plant
from ltv_plant.sensors import SensorBlock, SensorParams
from ltv_plant.vehicle import ActuatorParams, VehicleParams
from ltv_rcs.pwpf import PwpfModulator, PwpfParams

from .flight_sensors import flight_sensor_spec
from .names import SensorModel, ThrottleLag

STREAMS = ("dispersion", "sensors", "wind", "faults", "fault_draw", "imu", "gnss", "altimeter", "alignment")
"""Independent random streams of a run, spawned in this order from the run's seed (``SeedSequence.spawn``
gives child i the same numbers whatever the number of children, so adding ``faults`` last left the
other streams unchanged; only the ``*_noise`` faults draw from it; ``fault_draw`` gives a campaign
member its faults from the scenario's ``fault_draws``; ``imu``, ``gnss`` and ``altimeter`` are the
flight sensors' own and ``alignment`` the navigation's start error, drawn from only with
``sensors.model: flight``)."""


def generators(seed: int) -> dict[str, np.random.Generator]:
    """One PCG64 generator per stream, from ``SeedSequence(seed).spawn``."""
    children = np.random.SeedSequence(seed).spawn(len(STREAMS))
    return {name: np.random.Generator(np.random.PCG64(c)) for name, c in zip(STREAMS, children)}


@dataclass(frozen=True)
class Dispersion:
    """Relative deviations of the uncertain parameters (section 6.3), constant during a run."""

    cd: float = 0.0
    focus: float = 0.0
    mass: float = 0.0
    inertia: float = 0.0

    @staticmethod
    def draw(cfg: dict, rng: np.random.Generator) -> "Dispersion":
        d = cfg["dispersion"]
        z = rng.standard_normal(4).tolist()  # Python floats: the scalar engines stay on float arithmetic
        return Dispersion(d["cd_sigma"] * z[0], d["focus_sigma"] * z[1], d["mass_sigma"] * z[2],
                          d["inertia_sigma"] * z[3])


@dataclass(frozen=True)
class System:
    """The blocks of one flight, named as the ROS nodes are."""

    plant: Plant
    wind: WindBlock
    sensors: SensorBlock
    gnc: Gnc
    rcs: PwpfModulator
    navigation_mode: str
    dispersion: Dispersion
    timeout_s: float
    crash_speed_mps: float
    mission: Mission
    faults: FaultSchedule = FaultSchedule()
    retargets: RetargetSchedule = RetargetSchedule()  # the scenario's mission.retarget (ltv_gnc.retarget)
    flight_sensors: FlightSensorBlock | None = None  # sensors.model: flight (ltv_plant.flight_sensors.suite)
    site: LaunchSite | None = None  # where the GNSS fixes' latitude and longitude are reckoned from

    @functools.cached_property
    def earth_rate_local_radps(self) -> tuple:
        """The Earth's rotation in launch-frame axes [rad/s] (what the flight sensors' gyros sense beside the
        body rates; zero on the flat Earth).
        """
        return self.gnc.navigator.earth_rate_local_radps if self.flight_sensors is not None else (0.0, 0.0, 0.0)

    @property
    def truth_fed(self) -> bool:
        """The GNC also reads the true state: ``navigation.mode`` truth, or paper (true velocity and rates)."""
        return self.navigation_mode in TRUTH_FED

    @property
    def blocks(self) -> tuple:
        """The blocks of a flight in the order of a tick (:mod:`ltv_engines.tick`)."""
        if self.flight_sensors is None:
            return (self.wind, self.sensors, self.gnc, self.rcs, self.plant)
        return (self.wind, self.sensors, self.flight_sensors, self.gnc, self.rcs, self.plant)

    @functools.cached_property
    def reference_phase(self) -> ReferencePhase:
        """The phase that phase-triggered faults and the descent yardstick follow, stepped by the plant's
        host at the GNC rate on the true state (:mod:`ltv_gnc.reference_phase`): up to the start of the
        descent, or to the end when a fault of the run is triggered on a phase.
        """
        guidance = self.gnc.guidance
        if isinstance(guidance, OptimalGuidance):  # capability up to the descent
            guidance = guidance.capability
        return ReferencePhase(guidance, self.gnc.period_s, follows_faults=self.faults.needs_phase)


def vehicle_params(cfg: dict) -> VehicleParams:
    v = cfg["vehicle"]
    return VehicleParams(**v)


def actuator_params(cfg: dict) -> ActuatorParams:
    a = cfg["actuators"]
    return ActuatorParams(
        tau_throttle_s=a["tau_throttle_s"], tau_gimbal_n_s=a["tau_gimbal_n_s"], tau_gimbal_m_s=a["tau_gimbal_m_s"],
        tau_roll_s=a["tau_roll_s"], gimbal_max_rad=math.radians(a["gimbal_max_deg"]),
        gimbal_rate_max_radps=math.radians(a["gimbal_rate_max_degps"]),
        throttle_lag_unclipped=a["throttle_lag"] == ThrottleLag.UNCLIPPED)


def earth_of(cfg: dict) -> Earth:
    """The Earth model of the scenario's ``earth`` section (the flat Earth centred on the ``site``)."""
    e, site = cfg["earth"], cfg["site"]
    return make_earth(e["model"], radius_m=e["radius_m"], rotating=e["rotating"], rotation_radps=e["rotation_radps"],
                      gm_m3ps2=e["gm_m3ps2"], j2=e["j2"], semi_major_axis_m=e["semi_major_axis_m"],
                      inverse_flattening=e["inverse_flattening"], latitude0=math.radians(site["latitude_deg"]),
                      longitude0=math.radians(site["longitude_deg"]))


def launch_site(cfg: dict) -> LaunchSite:
    """The pad of the scenario's ``site`` on its Earth: the origin and axes of the launch frame."""
    s = cfg["site"]
    return LaunchSite(earth_of(cfg), math.radians(s["latitude_deg"]), math.radians(s["longitude_deg"]),
                      s["altitude_m"], math.radians(s["azimuth_deg"]))


def plant_earth(cfg: dict) -> LaunchSite | None:
    """The Earth of the LTV plant (``PlantModel.earth``): None on the flat Earth (uniform gravity, the
    default), else the launch site on the round or WGS-84 Earth.
    """
    return None if cfg["earth"]["model"] == EarthModel.FLAT else launch_site(cfg)


def earth_rate_of(cfg: dict) -> tuple[float, float, float]:
    """The Earth's rotation in the launch frame's axes [rad/s] (zero on the flat Earth and a still one)."""
    site = plant_earth(cfg)
    if site is None:
        return (0.0, 0.0, 0.0)
    return tuple(float(v) for v in earth_rate_local(np.asarray(site.kernel_params(), dtype=float)))


def nominal_model(cfg: dict) -> PlantModel:
    """The vehicle as the GNC designer knows it (no dispersion), in the launch frame taken as inertial
    with uniform gravity: g0 on the flat Earth, the gravity at the pad on another (the plant's own
    model adds the Earth, :func:`plant_earth`).
    """
    site = plant_earth(cfg)
    if site is None:
        return PlantModel(vehicle_params(cfg), actuator_params(cfg))
    return PlantModel(vehicle_params(cfg), actuator_params(cfg), gravity_mps2=site.pad_gravity_mps2)


def mission(cfg: dict) -> Mission:
    """The GNC's flight plan (the retarget events are the plant's: :func:`retarget_schedule`)."""
    return Mission(**{k: v for k, v in cfg["mission"].items() if k != "retarget"})


def retarget_schedule(cfg: dict) -> RetargetSchedule:
    """The scenario's ``mission.retarget`` events (already validated) from the mission's target."""
    return RetargetSchedule(parse_retargets(cfg["mission"]["retarget"]), mission(cfg).target)


def guidance_block(nominal, ms: Mission, gains: Gains, period_s: float):
    """The guidance of ``ms.guidance``: :class:`Guidance` (capability, paper, shaped), or for ``optimal``
    the :class:`OptimalGuidance` around the capability guidance.
    """
    if ms.guidance != GuidanceKind.OPTIMAL:
        return Guidance(nominal, ms, gains, period_s)
    return OptimalGuidance.of(Guidance(nominal, replace(ms, guidance=GuidanceKind.CAPABILITY.value), gains, period_s),
                              ms.optimal_resolve_hz)


def build(cfg: dict, seed: int | None = None, disperse: bool = False) -> tuple[System, dict]:
    """Blocks and the run's random generators for ``cfg`` and ``seed`` (default: the scenario's)."""
    seed = cfg["run"]["seed"] if seed is None else seed
    rngs = generators(seed)
    disp = Dispersion.draw(cfg, rngs["dispersion"]) if disperse else Dispersion()
    nominal = nominal_model(cfg)
    veh = nominal.vehicle
    true_vehicle = replace(
        veh,
        cd_scale=1.0 + disp.cd,
        focus_offset_m=veh.focus_offset_m * (1.0 + disp.focus),
        mass_initial_kg=veh.mass_initial_kg * (1.0 + disp.mass),
        inertia_scale=1.0 + disp.inertia,
    )
    r = cfg["rates"]
    period = 1.0 / r["plant_hz"]
    faults = fault_schedule(cfg, rngs["fault_draw"] if disperse else None)
    ic = cfg["initial"]
    run = cfg["run"]
    plant = Plant(replace(nominal, vehicle=true_vehicle, earth=plant_earth(cfg)),
                  InitialConditions(ic["position_m"], ic["velocity_mps"], ic["pitch_deg"]),
                  period, r["integrator_substeps"], run["touchdown_arm_altitude_m"], faults=faults)
    env = cfg["environment"]
    wind = WindBlock(WindParams(uniform_mps=env["wind_mps"], turbulence_enabled=env["turbulence"],
                                turbulence_intensity=env["turbulence_intensity"],
                                turbulence_layer_m=env["turbulence_layer_m"],
                                airspeed_floor_mps=env["airspeed_floor_mps"]), 1.0 / r["sensors_hz"], faults=faults)
    s = cfg["sensors"]
    sensors = SensorBlock(SensorParams(attitude_noise_deg=s["attitude_noise_deg"],
                                       position_noise_m=s["position_noise_m"], rate_noise_radps=s["rate_noise_radps"],
                                       accel_noise_mps2=s["accel_noise_mps2"], enabled=s["enabled"],
                                       noise_hold_s=s["noise_hold_s"], noise_correlation_s=s["noise_correlation_s"]),
                          1.0 / r["sensors_hz"], faults=faults)
    gnc_period = 1.0 / r["gnc_hz"]
    pos_sigma = s["position_noise_m"] / math.sqrt(3.0) if s["enabled"] else 0.0
    flight = FlightSensorBlock(flight_sensor_spec(cfg)) if s["model"] == SensorModel.FLIGHT else None
    if flight is None:
        nav = Navigator(gnc_period, cfg["navigation"]["accel_sigma_mps2"], pos_sigma, tuple(ic["velocity_mps"]),
                        nominal.gravity_mps2)
    else:
        x0 = plant.initial_state().x
        start = aligned_start(x0[POSITION], x0[VELOCITY], x0[QUATERNION], rngs["alignment"])
        nav = FlightNavigator(flight.spec, nominal.gravity_mps2, *start, earth_rate_of(cfg), period_s=gnc_period)
    ms = mission(cfg)
    gnc = Gnc(nav, guidance_block(nominal, ms, Gains(**cfg["gains"]), gnc_period), gnc_period,
              navigation_mode=cfg["navigation"]["mode"])
    rc = cfg["rcs"]
    rcs = PwpfModulator(PwpfParams(gain=rc["gain"], tau_s=rc["tau_s"], u_on=rc["u_on"], u_off=rc["u_off"]),
                        1.0 / r["rcs_hz"])
    system = System(plant, wind, sensors, gnc, rcs, cfg["navigation"]["mode"], disp, run["timeout_s"],
                    run["crash_speed_mps"], ms, faults, retarget_schedule(cfg), flight,
                    launch_site(cfg) if flight is not None else None)
    return system, rngs


def fault_schedule(cfg: dict, draw_rng=None) -> FaultSchedule:
    """The scenario's ``faults:`` (already validated) as a schedule on the plant tick; with ``draw_rng``
    (a dispersed run: campaign members, ``ltv run --disperse``) plus the faults drawn from ``fault_draws``.
    """
    raw = list(cfg.get("faults") or [])
    if draw_rng is not None and cfg.get("fault_draws"):
        from ltv_plant.faults import draw_faults

        raw += draw_faults(cfg["fault_draws"], draw_rng)
    specs = parse_faults(raw, "faults", cfg["mission"]["kind"])
    return FaultSchedule(specs, 1.0 / cfg["rates"]["plant_hz"])
