"""The scenario's keys: a type, an allowed range, a default, a unit and a meaning for each."""
from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any


@dataclass(frozen=True)
class Field:
    default: Any
    kind: str  # 'float', 'int', 'bool', 'str', 'vec3', 'pair'
    lo: float | None = None
    hi: float | None = None
    choices: tuple | None = None
    unit: str = ""
    doc: str = ""

    def allowed(self) -> str:
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        rng = []
        if self.lo is not None and self.hi is not None:
            rng.append(f"{self.lo:g} to {self.hi:g}{(' ' + self.unit) if self.unit else ''}")
        what = {"float": "a number", "int": "an integer", "vec3": "a list of 3 numbers",
                "pair": "a list of 2 numbers", "str": "a string",
                "retargets": "a list of {at_time_s | at_altitude_m, x_m, z_m}"}[self.kind]
        return what + (" from " + rng[0] if rng else "")


def F(default, lo=None, hi=None, unit="", doc=""):
    return Field(float(default), "float", lo, hi, unit=unit, doc=doc)


def Int(default, lo=None, hi=None, doc=""):
    return Field(int(default), "int", lo, hi, doc=doc)


def V3(default, lo=None, hi=None, unit="", doc=""):
    return Field(tuple(float(v) for v in default), "vec3", lo, hi, unit=unit, doc=doc)


def P2(default, lo=None, hi=None, unit="", doc=""):
    return Field(tuple(float(v) for v in default), "pair", lo, hi, unit=unit, doc=doc)


def B(default, doc=""):
    return Field(bool(default), "bool", doc=doc)


def S(default, choices=None, doc=""):
    return Field(default, "str", choices=choices, doc=doc)


def Choice(vocabulary: type[StrEnum], default: StrEnum, doc: str = "") -> Field:
    """A string key that takes one of the members of an enum.

    Parameters
    ----------
    vocabulary : type[StrEnum]
        The closed set; its members' values, in their order, are the allowed values.
    default : StrEnum
        The member a scenario that omits the key gets.
    doc : str
        The key's meaning.

    Returns
    -------
    Field
        A ``str`` field holding plain strings (a scenario, its YAML and its JSON keep the text).
    """
    return S(vocabulary(default).value, tuple(m.value for m in vocabulary), doc)
