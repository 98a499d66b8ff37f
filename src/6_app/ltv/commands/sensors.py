"""``ltv sensors SCENARIO``: the Allan deviation of a static IMU beside its datasheet.

The IMU is a preset of :mod:`ltv_plant.flight_sensors.imu` (``--preset``) or the scenario's own
``imu`` section (its ``preset``, ``stim300`` by default, and the datasheet keys it gives
overriding it), else the ``stim300`` preset.  It rests level and nose up for ``--hours`` at its
rate (``--rate`` lowers it: the random walks are densities, the curve at tau >= 1 s keeps them;
an hours-long record at 400 Hz is large), simulated by
:func:`ltv_plant.flight_sensors.allan.static_imu_allan` from ``--seed`` (default ``run.seed``).
The constant Earth rate a rotating Earth adds to the gyros leaves an Allan deviation unchanged, so the
unit is simulated without it.

Written to ``--out`` (default ``runs/<scenario>-sensors-<timestamp>/``):

* ``allan.png``: the gyro and accelerometer curves with the datasheet's random-walk line and its
  flat 0.664 B (:mod:`ltv_tools.figures.allan`);
* ``allan.csv``: ``tau_s`` and the Allan deviation of each axis, SI (rad/s, m/s^2);
* ``allan_summary.json``: the specification, the datasheet values and what the curves show (the
  mean over the axes at tau = 1 s and the fitted noise terms).
"""
from __future__ import annotations

import dataclasses
import json
import math
import textwrap
from pathlib import Path

from ltv_assembly.scenario import ScenarioError

from .common import EXIT_OK, SCENARIO_HELP, SET_HELP, load_vehicle_scenario

DEFAULT_PRESET = "stim300"
MIN_DURATION_S = 20.0
"""The shortest record: tau = 1 s needs windows of 2 s and a few dozen of them."""
MAX_SAMPLES = 6_000_000
"""The longest record in samples (about 3 GB of intermediate arrays): ``--hours`` x ``--rate``."""
CSV_AXES = ("gyro_x_radps", "gyro_y_radps", "gyro_z_radps", "accel_x_mps2", "accel_y_mps2", "accel_z_mps2")


def imu_spec(cfg: dict, preset_name: str | None):
    """The IMU of the command: ``--preset``, else the scenario's ``imu`` section (its preset with the keys
    it gives, :func:`ltv_assembly.flight_sensors.imu_spec`).

    Returns
    -------
    tuple of (ImuSpec, str)
        the specification and where it comes from (for the output).
    """
    from ltv_assembly.flight_sensors import imu_spec as scenario_imu
    from ltv_plant.flight_sensors.imu import preset, validate_imu_spec

    try:
        if preset_name is not None:
            return validate_imu_spec(preset(preset_name, field="--preset")), f"preset {preset_name}"
        section = cfg["imu"]
        given = sorted(k for k, v in section.items() if k != "preset" and v is not None)
        return scenario_imu(cfg), (f"the scenario's imu section (preset {section['preset']}"
                                   + (f", with {', '.join(given)}" if given else "") + ")")
    except (ValueError, TypeError) as exc:
        raise ScenarioError(str(exc)) from None


def check_record(hours: float, rate_hz: float) -> None:
    """``--hours`` and the rate give a record of MIN_DURATION_S to MAX_SAMPLES samples; else ScenarioError."""
    if not math.isfinite(hours) or hours * 3600.0 < MIN_DURATION_S:
        raise ScenarioError(f"--hours: {hours:g} is out of range; allowed >= {MIN_DURATION_S / 3600.0:.4g} "
                            f"({MIN_DURATION_S:g} s)")
    if not math.isfinite(rate_hz) or rate_hz <= 0.0:
        raise ScenarioError(f"--rate: {rate_hz:g} is out of range; allowed > 0 Hz")
    if hours * 3600.0 * rate_hz > MAX_SAMPLES:
        raise ScenarioError(f"--hours: {hours:g} h at {rate_hz:g} Hz is {hours * 3600.0 * rate_hz:.3g} samples; "
                            f"allowed at most {MAX_SAMPLES:.3g} (lower --rate: the curve above tau = 1 s keeps "
                            f"the datasheet's terms)")


def write_csv(path: Path, result) -> None:
    """``tau_s`` and the six Allan deviations, SI, one row per cluster time."""
    import numpy as np

    table = np.column_stack((result.tau_s, result.gyro_adev_radps, result.accel_adev_mps2))
    np.savetxt(path, table, delimiter=",", header=",".join(("tau_s",) + CSV_AXES), comments="", fmt="%.10g")


def summary(result, spec, source: str, duration_s: float, seed: int) -> dict:
    """What the curves show beside the datasheet values (SI), for allan_summary.json and stdout."""
    import numpy as np

    one = int(np.argmin(abs(result.tau_s - 1.0)))
    fits = {"gyro": result.gyro_fit, "accel": result.accel_fit}
    shown = {
        "gyro_adev_at_1s_radps": float(np.mean(result.gyro_adev_radps[one])),
        "accel_adev_at_1s_mps2": float(np.mean(result.accel_adev_mps2[one])),
        "gyro_flat_radps": float(np.mean([f.flat for f in fits["gyro"]])),
        "accel_flat_mps2": float(np.mean([f.flat for f in fits["accel"]])),
    }
    return {"source": source, "duration_s": duration_s, "seed": seed, "tau_nearest_1s": float(result.tau_s[one]),
            "spec": dataclasses.asdict(spec), "datasheet": result.datasheet, "simulated": shown,
            "fits": {k: [f._asdict() for f in v] for k, v in fits.items()}}


def describe(report: dict) -> str:
    """The summary's comparison, one line per term."""
    lines = [f"static IMU: {report['source']}; {report['duration_s'] / 3600.0:g} h, seed {report['seed']}:",
             f"{'term':<24s}{'datasheet':>14s}{'simulated':>14s}{'ratio':>8s}"]
    for key, value in report["datasheet"].items():
        got = report["simulated"][key]
        ratio = f"{got / value:8.3f}" if value > 0.0 else f"{'-':>8s}"
        lines.append(f"{key:<24s}{value:14.4g}{got:14.4g}{ratio}")
    lines.append("(flat: the fitted F of avar = N^2/tau + F^2 + K^2 tau/3; it shows only where the bias instability "
                 "rises above the white noise within the record)")
    return "\n".join(lines)


def cmd_sensors(args) -> int:
    import numpy as np

    from ltv_plant.flight_sensors.allan import static_imu_allan

    cfg = load_vehicle_scenario(args.scenario, args.set, "ltv sensors")
    spec, source = imu_spec(cfg, args.preset)
    if args.rate is not None:
        spec = dataclasses.replace(spec, rate_hz=args.rate)
    check_record(args.hours, spec.rate_hz)
    seed = cfg["run"]["seed"] if args.seed is None else args.seed
    if seed < 0:
        raise ScenarioError(f"--seed: {seed} is out of range; allowed >= 0")
    from ltv.api import check_out_dir
    from ltv_engines.summary import default_run_dir

    out = Path(args.out) if args.out else default_run_dir(f"{cfg['name']}-sensors")
    check_out_dir(out)
    duration_s = args.hours * 3600.0
    result = static_imu_allan(spec, duration_s, np.random.Generator(np.random.PCG64(seed)))
    out.mkdir(parents=True, exist_ok=True)
    from ltv_tools.figures.allan import plot_static_allan

    plot_static_allan(result, out / "allan.png", f"{cfg['name']}: {source.split(' (')[0]}")
    write_csv(out / "allan.csv", result)
    report = summary(result, spec, source, duration_s, seed)
    (out / "allan_summary.json").write_text(json.dumps(report, indent=2) + "\n")
    print(describe(report))
    print(f"sensors folder: {out}")
    return EXIT_OK


def add_parser(sub) -> None:
    from ltv_plant.flight_sensors.imu import PRESETS

    p = sub.add_parser("sensors", help="Allan deviation of a static IMU beside its datasheet",
                       description=textwrap.fill(
                           "Simulate the scenario's IMU (or a preset) at rest for a stated time and write its Allan "
                           "deviation plot beside the datasheet's random walks at tau = 1 s and bias instability "
                           "flat (allan.png), the curves (allan.csv, SI) and the comparison (allan_summary.json).",
                           78))
    p.add_argument("scenario", help=SCENARIO_HELP)
    p.add_argument("--preset", metavar="NAME", help=f"an IMU preset ({', '.join(PRESETS)}); default the scenario's "
                   f"imu section (imu.preset, default {DEFAULT_PRESET})")
    p.add_argument("--hours", type=float, default=1.0, help="simulated time at rest [h] (default 1)")
    p.add_argument("--rate", type=float, metavar="HZ", help="sample at this rate instead of the IMU's own [Hz]")
    p.add_argument("--seed", type=int, help="the generator's seed (default the scenario's run.seed)")
    p.add_argument("--out", help="output folder (default runs/<scenario>-sensors-<timestamp>/)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help=SET_HELP)
    p.set_defaults(func=cmd_sensors)
