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


def unresolved_imports(src: Path) -> list[str]:
    """Imports of the project's own packages (absolute or relative, also inside functions) that name
    a module that does not exist: a lazy import in a rarely run function fails only when it runs."""
    table = layers(src)
    bad = []
    for pkg, (_level, folder) in table.items():
        root = src / folder
        for path in sorted((root / pkg).rglob("*.py")):
            package = ".".join(path.relative_to(root).with_suffix("").parts[:-1])
            tree = ast.parse(path.read_text(), str(path))
            for node in ast.walk(tree):
                if isinstance(node, ast.ImportFrom) and node.level:
                    base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                    mod = ".".join(base + ([node.module] if node.module else []))
                    names = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom) and node.module:
                    mod, names = node.module, [a.name for a in node.names]
                elif isinstance(node, ast.Import):
                    mod, names = None, [a.name for a in node.names]
                else:
                    continue
                targets = [mod] if mod else names
                for target in targets:
                    if target.split(".")[0] not in table:
                        continue
                    t = table[target.split(".")[0]][1]
                    as_path = src / t / Path(*target.split("."))
                    if not (as_path.with_suffix(".py").is_file() or (as_path / "__init__.py").is_file()):
                        bad.append(f"{path.relative_to(src)}:{node.lineno} imports {target}, which does not exist")
                    elif mod and (as_path / "__init__.py").is_file():  # from package import submodule-or-name
                        for n in names:
                            sub = as_path / n
                            text = (as_path / "__init__.py").read_text()
                            if not (sub.with_suffix(".py").is_file() or (sub / "__init__.py").is_file()
                                    or re.search(rf"\b{re.escape(n)}\b", text)):
                                bad.append(f"{path.relative_to(src)}:{node.lineno} imports {n} from {target}, "
                                           "which has no such module or name")
    return bad


def test_every_internal_import_names_a_module_that_exists():
    assert unresolved_imports(SRC) == []


def test_the_import_check_fails_on_a_planted_missing_module(tmp_path):
    pkg = tmp_path / "src" / "5_tools" / "tool_pkg"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "real.py").write_text("X = 1\n")
    (pkg / "user.py").write_text("def f():\n    from .gone import y\n    from .real import X\n    from tool_pkg import real\n")
    bad = unresolved_imports(tmp_path / "src")
    assert len(bad) == 1 and "tool_pkg.gone" in bad[0]


# -- module size and the architecture page's module table ---------------------------------------------
MAX_MODULE_LINES = 800
DOCUMENTED_LAYERS = ("3_nodes", "5_tools")  # each of their modules has a row (its one role) in the table


def long_modules(src: Path, limit: int = MAX_MODULE_LINES) -> list[str]:
    """The modules of ``src`` longer than ``limit`` lines, with their length."""
    out = []
    for path in sorted(src.rglob("*.py")):
        n = len(path.read_text().splitlines())
        if n > limit:
            out.append(f"{path.relative_to(src)}: {n} lines")
    return out


def documented_modules(text: str) -> set[str]:
    """The dotted module names of the table rows of docs/architecture.md (``| layer | `a.b`, `.c` | role |``).

    A name starting with a dot is a sibling of the full name before it in the same cell.
    """
    names = set()
    for line in text.splitlines():
        cells = line.split("|")
        if len(cells) < 4 or not cells[1].strip().isdigit():
            continue
        last = None
        for name in re.findall(r"`([\w.*]+)`", cells[2]):
            if name.startswith(".") and last:
                name = last.rsplit(".", 1)[0] + name
            names.add(name)
            last = name
    return names


def undocumented_modules(src: Path, text: str) -> list[str]:
    """The modules of the documented layers that have no row of their own (nor a ``pkg.*`` row)."""
    names = documented_modules(text)
    missing = []
    for folder in DOCUMENTED_LAYERS:
        for path in sorted((src / folder).rglob("*.py")):
            if path.name == "__init__.py":
                continue
            dotted = ".".join(path.relative_to(src / folder).with_suffix("").parts)
            parents = [dotted.rsplit(".", k)[0] + ".*" for k in range(1, dotted.count(".") + 1)]
            if dotted not in names and not any(p in names for p in parents):
                missing.append(dotted)
    return missing


def test_no_module_of_src_is_longer_than_800_lines():
    assert long_modules(SRC) == []


def test_every_module_of_the_nodes_and_tools_layers_has_its_role_in_docs_architecture():
    assert undocumented_modules(SRC, (ROOT / "docs" / "architecture.md").read_text()) == []


def test_the_size_and_table_checks_fail_on_planted_cases(tmp_path):
    (tmp_path / "3_nodes" / "pkg").mkdir(parents=True)
    (tmp_path / "3_nodes" / "pkg" / "big.py").write_text("x = 1\n" * (MAX_MODULE_LINES + 1))
    (tmp_path / "3_nodes" / "pkg" / "small.py").write_text("x = 1\n")
    (tmp_path / "5_tools").mkdir()
    assert long_modules(tmp_path) == [f"3_nodes/pkg/big.py: {MAX_MODULE_LINES + 1} lines"]
    assert undocumented_modules(tmp_path, "| 3 | `pkg.big` | a role |\n") == ["pkg.small"]
    assert undocumented_modules(tmp_path, "| 3 | `pkg.big`, `.small` | roles |\n") == []
