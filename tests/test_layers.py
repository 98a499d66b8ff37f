"""The source tree is layered (docs/architecture.md): ``src/<n>_<layer>/<package>``; a module may
import only packages of its own layer or of layers below it, and the models use no ROS.

The check reads every ``import`` statement (also those inside functions) with :mod:`ast`;
it is shown to fail on a planted upward import."""
from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
ROS_MODULES = {"rclpy", "std_msgs", "sensor_msgs", "geometry_msgs", "rosgraph_msgs", "builtin_interfaces",
               "rosidl_runtime_py", "rerun", "mcap", "mcap_ros2"}
MODEL_LAYER = 1


def layers(src: Path) -> dict[str, tuple[int, str]]:
    """package name -> (layer number, layer folder), from the folder names ``<n>_<name>``."""
    out = {}
    for folder in sorted(src.iterdir()):
        m = re.fullmatch(r"(\d+)_\w+", folder.name)
        if m and folder.is_dir():
            for pkg in folder.iterdir():
                if (pkg / "__init__.py").is_file():
                    out[pkg.name] = (int(m.group(1)), folder.name)
    return out


def imported_modules(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(), str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module":
            if node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
                found.append((node.lineno, node.args[0].value))
    return found


def layer_violations(src: Path) -> list[str]:
    table = layers(src)
    bad = []
    for pkg, (level, folder) in table.items():
        for path in sorted((src / folder / pkg).rglob("*.py")):
            for line, mod in imported_modules(path):
                top = mod.split(".")[0]
                where = f"{path.relative_to(src)}:{line}"
                if top in table and table[top][0] > level:
                    bad.append(f"{where} (layer {level}) imports {mod} (layer {table[top][0]})")
                if level == MODEL_LAYER and top in ROS_MODULES:
                    bad.append(f"{where}: a model imports {mod} (models are numpy/scipy only)")
    return bad


def test_every_package_sits_in_a_layer_folder():
    table = layers(SRC)
    assert {"ltv_plant", "ltv_gnc", "ltv_rcs"} == {p for p, (n, _) in table.items() if n == 1}
    assert table["ltv_msgs_py"][0] < table["ltv_nodes"][0] < table["ltv_engines"][0] < table["ltv_tools"][0] \
        < table["ltv"][0]
    stray = [p.name for p in ROOT.iterdir() if (p / "__init__.py").is_file()]
    assert not stray, f"packages outside src/<layer>/: {stray}"


def test_no_module_imports_from_a_layer_above_its_own():
    bad = layer_violations(SRC)
    assert not bad, "\n".join(bad)


def test_the_check_fails_on_a_planted_upward_import(tmp_path):
    for folder, pkg, body in (("1_models", "ltv_plant", "import numpy\n"),
                              ("2_contract", "ltv_assembly", "from ltv_plant import x\n"),
                              ("4_engines", "ltv_engines", "import ltv_assembly\n")):
        (tmp_path / folder / pkg).mkdir(parents=True)
        (tmp_path / folder / pkg / "__init__.py").write_text("")
        (tmp_path / folder / pkg / "m.py").write_text(body)
    assert layer_violations(tmp_path) == []
    (tmp_path / "1_models" / "ltv_plant" / "bad.py").write_text(
        "def f():\n    from ltv_engines.batch import fly_batch\n    import rclpy\n")
    (tmp_path / "2_contract" / "ltv_assembly" / "bad.py").write_text(
        "import importlib\nimportlib.import_module('ltv_engines.x')\n")
    bad = layer_violations(tmp_path)
    assert len(bad) == 3, bad
    assert any("imports ltv_engines.batch (layer 4)" in b for b in bad)
    assert any("a model imports rclpy" in b for b in bad)
    assert any("ltv_assembly/bad.py:2" in b for b in bad)
