"""``ltv keys [SECTION]``: every scenario key with its unit, default, allowed range and meaning.

A scenario file gives only what differs from these defaults (the paper's values
where it has one); ``--set SECTION.KEY=VALUE`` overrides one on the command line.
"""
from __future__ import annotations

import json
import sys

from .common import EXIT_BAD_INPUT, EXIT_OK


def rows(section: str | None = None) -> list[dict]:
    from ltv_assembly.scenario import SCHEMA

    out = []
    for sec, fields in SCHEMA.items():
        if section and sec != section:
            continue
        for key, f in fields.items():
            default = list(f.default) if isinstance(f.default, tuple) else f.default
            out.append({"key": f"{sec}.{key}", "type": f.kind, "unit": f.unit, "default": default,
                        "min": f.lo, "max": f.hi, "choices": list(f.choices) if f.choices else None,
                        "allowed": f.allowed(), "doc": f.doc})
    return out


def _fmt_default(v) -> str:
    if v is None:
        return "(preset)"  # imu.*: the preset's value
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:g}" for x in v) + "]"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v).lower() if isinstance(v, bool) else str(v)


def cmd_keys(args) -> int:
    from ltv_assembly.scenario import SCHEMA

    if args.section and args.section not in SCHEMA:
        from ltv_assembly.scenario import did_you_mean

        hint = did_you_mean(args.section, SCHEMA) or ";"
        print(f"error: no section {args.section!r}{hint} sections: {', '.join(SCHEMA)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    table = rows(args.section)
    if args.json:
        print(json.dumps(table, indent=2))
        return EXIT_OK
    width = max(len(r["key"]) for r in table)
    print(f"# scenario keys: {'KEY':<{width - 2}s} {'UNIT':<7s} {'DEFAULT':<18s} ALLOWED -- MEANING")
    for r in table:
        print(f"{r['key']:<{width}s}  {r['unit'] or '-':<7s} {_fmt_default(r['default']):<18s} {r['allowed']}"
              + (f" -- {r['doc']}" if r["doc"] else ""))
    return EXIT_OK


def add_parser(sub) -> None:
    k = sub.add_parser("keys", help="list the scenario keys with units, defaults and allowed ranges",
                       description=__doc__)
    k.add_argument("section", nargs="?", help="only this section (mission, vehicle, sensors, ...)")
    k.add_argument("--json", action="store_true", help="print the table as JSON")
    k.set_defaults(func=cmd_keys)
