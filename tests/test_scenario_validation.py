"""Scenario validation: every class of bad input gives its named error.

Checked twice: ``ltv_assembly.scenario.validate``/``load`` raise ScenarioError whose
message names the key path and what is allowed, and the CLI
(``ltv run bad.yaml --out DIR``) exits with code 2, names the key on stderr and
leaves no run folder behind.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ltv.commands.keys import rows as key_rows
from ltv_assembly.names import SensorModel, ThrottleLag
from ltv_assembly.scenario import SCHEMA, ScenarioError, defaults, load, validate
from ltv_gnc.gnc import NavigationMode
from ltv_gnc.guidance_types import GuidanceKind
from ltv_plant.earth import EarthModel
from ltv_plant.environment import TurbulenceIntensity
from ltv_plant.mission import MissionKind
from ltv_plant.rigid_body import RatesFrame, VelocityFrame

ROOT = Path(__file__).resolve().parents[1]
LTV = ROOT / ".venv" / "bin" / "ltv"


# (case id, raw mapping, substrings the message must contain)
BAD = [
    # unknown keys
    ("unknown-top", {"mision": {"speed_mps": 5}}, ["unknown key 'mision'", "allowed top-level keys", "mission"]),
    ("unknown-nested", {"mission": {"sped_mps": 5}}, ["unknown key 'mission.sped_mps'", "speed_mps"]),
    ("unknown-nested-rates", {"rates": {"plant": 50}}, ["rates.plant'", "plant_hz"]),
    # wrong types
    ("string-for-number", {"mission": {"speed_mps": "fast"}}, ["mission.speed_mps", "a number", "0.5 to 40", "'fast'"]),
    ("bool-for-number", {"vehicle": {"isp_s": True}}, ["vehicle.isp_s", "a number", "1 to 1000", "True"]),
    ("null-for-number", {"vehicle": {"isp_s": None}}, ["vehicle.isp_s", "a number"]),
    ("list-for-number", {"mission": {"altitude_m": [400]}}, ["mission.altitude_m", "a number"]),
    ("vec3-too-short", {"initial": {"position_m": [0.0, 0.1]}}, ["initial.position_m", "a list of 3 numbers"]),
    ("vec3-too-long", {"environment": {"wind_mps": [0, 0, 1, 0]}}, ["environment.wind_mps", "a list of 3 numbers"]),
    ("vec3-scalar", {"environment": {"wind_mps": 1.0}}, ["environment.wind_mps", "a list of 3 numbers"]),
    ("vec3-string-element", {"initial": {"velocity_mps": [0, "up", 0]}}, ["initial.velocity_mps", "'up'"]),
    ("pair-wrong-length", {"environment": {"turbulence_layer_m": [200.0]}},
     ["environment.turbulence_layer_m", "a list of 2 numbers"]),
    ("float-for-int", {"run": {"seed": 1.5}}, ["run.seed", "an integer"]),
    ("bool-for-int", {"rates": {"integrator_substeps": True}}, ["rates.integrator_substeps", "an integer"]),
    ("string-for-bool", {"sensors": {"enabled": "yes"}}, ["sensors.enabled", "true or false", "'yes'"]),
    ("int-for-bool", {"environment": {"turbulence": 1}}, ["environment.turbulence", "true or false"]),
    ("bad-choice", {"mission": {"kind": "diagonal"}}, ["mission.kind", "'vertical'", "'horizontal'", "'diagonal'"]),
    ("bad-choice-intensity", {"environment": {"turbulence_intensity": "extreme"}},
     ["environment.turbulence_intensity", "'light'", "'severe'"]),
    ("section-not-mapping", {"mission": 5}, ["mission", "expected a mapping", "speed_mps"]),
    ("name-not-string", {"name": 12}, ["name", "expected a string"]),
    # out of range
    ("above-range", {"mission": {"speed_mps": 100.0}}, ["mission.speed_mps", "100", "out of range", "0.5 to 40 m/s"]),
    ("below-range", {"vehicle": {"mass_initial_kg": 0.5}}, ["vehicle.mass_initial_kg", "out of range", "1 to 10000 kg"]),
    ("negative", {"sensors": {"position_noise_m": -0.3}}, ["sensors.position_noise_m", "out of range", "0 to 100 m"]),
    ("int-out-of-range", {"rates": {"integrator_substeps": 0}}, ["rates.integrator_substeps", "out of range", "1 to 100"]),
    ("vec3-element-out-of-range", {"initial": {"velocity_mps": [0.0, 60.0, 0.0]}},
     ["initial.velocity_mps", "60", "out of range", "-50 to 50 m/s"]),
    ("nan", {"mission": {"altitude_m": float("nan")}}, ["mission.altitude_m", "not finite"]),
    ("inf", {"vehicle": {"thrust_max_n": float("inf")}}, ["vehicle.thrust_max_n", "not finite"]),
    ("int-beyond-float", {"mission": {"speed_mps": 10**400}}, ["mission.speed_mps", "not finite"]),
    ("gain-negative", {"gains": {"k7": -0.32}}, ["gains.k7", "out of range", "0 to 100"]),
    # cross-checks
    ("propellant-ge-mass", {"vehicle": {"mass_initial_kg": 70.0, "propellant_kg": 70.0}},
     ["vehicle.propellant_kg", "must be below", "vehicle.mass_initial_kg", "70"]),
    ("propellant-gt-mass", {"vehicle": {"propellant_kg": 150.0}}, ["vehicle.propellant_kg", "must be below", "100"]),
    ("u_off-ge-u_on", {"rcs": {"u_on": 0.3, "u_off": 0.3}}, ["rcs.u_off", "must be below", "rcs.u_on"]),
    ("u_off-gt-u_on", {"rcs": {"u_off": 0.5}}, ["rcs.u_off", "0.5", "rcs.u_on", "0.45"]),
    ("rate-not-dividing", {"rates": {"sensors_hz": 30.0}}, ["rates.sensors_hz", "30", "rates.plant_hz", "50", "whole"]),
    ("rate-faster-than-plant", {"rates": {"gnc_hz": 100.0}}, ["rates.gnc_hz", "100", "rates.plant_hz"]),
    ("rate-not-dividing-plant-changed", {"rates": {"plant_hz": 100.0, "rcs_hz": 40.0}},
     ["rates.rcs_hz", "40", "100"]),
    ("braking-above-target", {"mission": {"altitude_m": 10.0, "braking_altitude_m": 20.0}},
     ["mission.braking_altitude_m", "must be below", "mission.altitude_m"]),
    ("horizontal-without-distance", {"mission": {"kind": "horizontal"}}, ["mission.distance_m", "horizontal"]),
    ("turbulence-layer-inverted", {"environment": {"turbulence_layer_m": [250.0, 200.0]}},
     ["environment.turbulence_layer_m", "lower bound", "250", "200"]),
]


@pytest.mark.parametrize("raw,expected", [pytest.param(r, e, id=i) for i, r, e in BAD])
def test_validate_names_the_key_and_what_is_allowed(raw, expected):
    with pytest.raises(ScenarioError) as err:
        validate(raw, "bad.yaml")
    msg = str(err.value)
    assert msg.startswith("bad.yaml: ")
    for part in expected:
        assert part in msg, (part, msg)


def test_not_a_mapping():
    for raw in ([1, 2], "mission", 3):
        with pytest.raises(ScenarioError, match="must be a mapping"):
            validate(raw, "bad.yaml")


def test_good_inputs_are_accepted_and_coerced():
    cfg = validate({}, "empty.yaml")
    assert cfg["name"] == "empty"
    for sec, fields in SCHEMA.items():
        assert cfg[sec] == defaults()[sec]
    cfg = validate({"mission": {"speed_mps": 7, "kind": "horizontal", "distance_m": 500},
                    "initial": {"position_m": [0, 1, 0]}, "rates": {"integrator_substeps": 4},
                    "sensors": None, "name": "x"}, "s.yaml")
    assert cfg["mission"]["speed_mps"] == 7.0 and isinstance(cfg["mission"]["speed_mps"], float)
    assert cfg["initial"]["position_m"] == (0.0, 1.0, 0.0)
    assert cfg["rates"]["integrator_substeps"] == 4 and isinstance(cfg["rates"]["integrator_substeps"], int)
    assert cfg["name"] == "x"
    # range bounds are inclusive
    validate({"mission": {"speed_mps": 0.5}}, "s.yaml")
    validate({"mission": {"speed_mps": 40}}, "s.yaml")
    # rates that divide the plant rate
    validate({"rates": {"plant_hz": 100.0, "sensors_hz": 50.0, "gnc_hz": 25.0, "rcs_hz": 100.0}}, "s.yaml")


@pytest.mark.parametrize("path", sorted((ROOT / "scenarios").glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_scenarios_are_valid(path):
    cfg = load(path)
    assert cfg["source"] == str(path)


def test_load_missing_file_and_invalid_yaml(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load(tmp_path / "nope.yaml")
    bad = tmp_path / "broken.yaml"
    bad.write_text("mission:\n  speed_mps: [1, 2\n")
    with pytest.raises(ScenarioError, match="not valid YAML") as err:
        load(bad)
    assert str(bad) in str(err.value)


def test_overrides_are_validated_too(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("mission:\n  speed_mps: 10\n")
    assert load(good, {"mission": {"altitude_m": 300}})["mission"]["altitude_m"] == 300.0
    with pytest.raises(ScenarioError, match=r"mission\.speed_mps.*out of range"):
        load(good, {"mission": {"speed_mps": 99}})


CLOSED_KEYS = [("mission.kind", MissionKind), ("mission.guidance", GuidanceKind),
               ("actuators.throttle_lag", ThrottleLag), ("environment.turbulence_intensity", TurbulenceIntensity),
               ("sensors.model", SensorModel), ("navigation.mode", NavigationMode), ("earth.model", EarthModel),
               ("body.velocity_relative_to", VelocityFrame), ("body.rates_relative_to", RatesFrame)]


@pytest.mark.parametrize("key, vocabulary", CLOSED_KEYS, ids=[k for k, _ in CLOSED_KEYS])
def test_a_closed_key_accepts_exactly_the_members_of_its_enum(key, vocabulary):
    """``ltv keys`` lists the enum's values, each validates to its plain text, anything else is refused."""
    (row,) = [r for r in key_rows() if r["key"] == key]
    assert row["choices"] == [m.value for m in vocabulary]
    assert type(row["default"]) is str and row["default"] in {m.value for m in vocabulary}
    section, name = key.split(".")
    for member in vocabulary:
        distance = {"distance_m": 500.0} if key == "mission.kind" else {}
        value = validate({section: {name: member.value} | distance}, "s.yaml")[section][name]
        assert value == member and type(value) is str  # a scenario dumped to YAML or JSON keeps the text
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        validate({section: {name: f"not-a-{name}"}}, "s.yaml")


# --------------------------------------------------------------------------- the CLI

def _ltv(*args, cwd):
    cmd = [str(LTV)] if LTV.exists() else [sys.executable, "-m", "ltv.cli"]
    return subprocess.run([*cmd, *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=60)


CLI_CASES = [
    ("unknown-nested", "mission:\n  sped_mps: 5\n", [], "mission.sped_mps"),
    ("wrong-type", "mission:\n  speed_mps: fast\n", [], "mission.speed_mps"),
    ("out-of-range", "vehicle:\n  isp_s: 5000\n", [], "vehicle.isp_s"),
    ("cross-check", "rates:\n  gnc_hz: 30\n", [], "rates.gnc_hz"),
    ("invalid-yaml", "mission: [1, 2\n", [], "not valid YAML"),
    ("bad-set", "mission:\n  speed_mps: 10\n", ["--set", "mission.speed_mps=abc"], "mission.speed_mps"),
    ("bad-set-syntax", "mission:\n  speed_mps: 10\n", ["--set", "speed=3"], "section.key=value"),
]


@pytest.mark.parametrize("text,extra,key", [pytest.param(t, e, k, id=i) for i, t, e, k in CLI_CASES])
def test_cli_rejects_bad_input_with_exit_code_2_and_no_run_folder(tmp_path, text, extra, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    out = tmp_path / "r"
    res = _ltv("run", bad, "--out", out, "--quiet", *extra, cwd=tmp_path)
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    assert key in res.stderr
    assert res.stderr.startswith("error: ")
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]  # no default runs/ folder either


def test_cli_missing_scenario_file(tmp_path):
    out = tmp_path / "r"
    res = _ltv("run", tmp_path / "missing.yaml", "--out", out, "--quiet", cwd=tmp_path)
    assert res.returncode == 2
    assert "missing.yaml" in res.stderr and "no such scenario file" in res.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_numbers_in_e_notation_without_a_dot_are_numbers(tmp_path):
    """YAML 1.1 reads 1e-3 and 3.986004418e14 (no dot, or no sign in the exponent) as strings; the messages
    print limits in that form (1e-05, 1e+09), so a scenario file and --set read them as the numbers they are,
    and a number YAML 1.1 already reads keeps its value."""
    from ltv.commands.common import parse_set

    scen = tmp_path / "e.yaml"
    scen.write_text("earth:\n  gm_m3ps2: 3.986004418e14\n  radius_m: 6371e3\nmission:\n  speed_mps: 1.2e1\n")
    cfg = load(scen, parse_set(["earth.rotation_radps=-7e-5", "mission.altitude_m=4E2", "vehicle.isp_s=2.2e+02"]))
    assert cfg["earth"]["gm_m3ps2"] == 3.986004418e14 and cfg["earth"]["radius_m"] == 6371000.0
    assert cfg["earth"]["rotation_radps"] == -7e-5 and cfg["mission"]["altitude_m"] == 400.0
    assert cfg["mission"]["speed_mps"] == 12.0 and cfg["vehicle"]["isp_s"] == 220.0
    with pytest.raises(ScenarioError, match="mission.speed_mps"):
        load(scen, parse_set(["mission.speed_mps=1e"]))  # not a number: still named
