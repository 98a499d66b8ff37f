"""Helpers shared by the ``ltv`` sub-commands."""
from __future__ import annotations

from ltv_assembly.scenario import ScenarioError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


def parse_set(values: list[str]) -> dict:
    """``--set section.key=value`` (value parsed as YAML) into a nested override mapping."""
    import yaml

    out: dict = {}
    for item in values or []:
        if "=" not in item or "." not in item.split("=", 1)[0]:
            raise ScenarioError(f"--set {item!r}: expected section.key=value, e.g. --set mission.speed_mps=12")
        key, raw = item.split("=", 1)
        section, sub = key.split(".", 1)
        out.setdefault(section, {})[sub] = yaml.safe_load(raw)
    return out


