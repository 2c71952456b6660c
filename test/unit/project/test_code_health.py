"""Habits that keep the code healthy, checked: the ROS-free cores never import rclpy or a node
module, and their public functions carry type hints; modules and functions stay short; no module
imports itself through others."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from data_paths import REPO

SRC = REPO / "src"
ROS_MODULES = {
    "rclpy",
    "rcl_interfaces",
    "std_msgs",
    "geometry_msgs",
    "nav_msgs",
    "visualization_msgs",
    "diagnostic_msgs",
    "rosgraph_msgs",
    "builtin_interfaces",
    "garrt_msgs",
    "lifecycle_msgs",
    "action_msgs",
    "std_srvs",
    "launch",
    "launch_ros",
    "ament_index_python",
}


def _modules():
    for package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
        yield from sorted((SRC / package / package).rglob("*.py"))


def _imported(tree: ast.AST) -> set[str]:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


# The modules allowed to use ROS: nodes and what translates for them. Every other module of the
# packages is a ROS-free core; a new ROS-side module must be named here, on purpose.
ROS_SIDE = {
    "garrt_enc": {"nodes/*", "ros/*"},
    "garrt_ais_sim": {"nodes/*", "bags/recorder"},
    "garrt_planner": {"nodes/*", "bridge/runner", "bridge/launch_actions"},
}


def _is_ros_side(path: Path) -> bool:
    package = path.relative_to(SRC).parts[0]
    module = path.relative_to(SRC / package / package).with_suffix("").as_posix()
    return any(
        module == name or (name.endswith("/*") and module.startswith(name[:-1])) for name in ROS_SIDE[package]
    )


def _ros_side_modules() -> set[str]:
    return {
        ".".join(p.relative_to(SRC / p.relative_to(SRC).parts[0]).with_suffix("").parts)
        for p in _modules()
        if _is_ros_side(p)
    }


CORES = [p for p in _modules() if not _is_ros_side(p)]


@pytest.mark.parametrize("path", CORES, ids=lambda p: p.relative_to(SRC).as_posix())
def test_core_modules_import_no_ros(path):
    tree = ast.parse(path.read_text())
    ros = sorted(name for name in _imported(tree) if name.split(".")[0] in ROS_MODULES)
    # a command may start ROS-side work when it runs (`garrt sim`, `garrt bag record`): imports inside
    # functions may name ROS-side modules, the module's own top level may not
    top_level = _imported(
        ast.Module(body=[n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)])
    )
    ros_side = sorted(top_level & _ros_side_modules())
    assert not ros and not ros_side, (
        f"{path.name} (a ROS-free core) imports ROS {ros} or ROS-side modules {ros_side}"
    )


@pytest.mark.parametrize("path", CORES, ids=lambda p: p.relative_to(SRC).as_posix())
def test_core_modules_import_no_node_module(path):
    tree = ast.parse(path.read_text())
    nodes = sorted(name for name in _imported(tree) if name.endswith("_node"))
    assert not nodes, f"{path.name} (a ROS-free core) imports node modules {nodes}"


@pytest.mark.parametrize("path", CORES, ids=lambda p: p.relative_to(SRC).as_posix())
def test_public_functions_of_core_modules_have_type_hints(path):
    tree = ast.parse(path.read_text())
    missing = []
    for node in tree.body:
        functions = [node] if isinstance(node, ast.FunctionDef) else []
        if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            functions = [f for f in node.body if isinstance(f, ast.FunctionDef)]
        for function in functions:
            if function.name.startswith("_"):
                continue
            args = [a for a in function.args.args + function.args.kwonlyargs if a.arg not in ("self", "cls")]
            if function.returns is None or any(a.annotation is None for a in args):
                missing.append(function.name)
    assert not missing, f"{path.name}: public functions without full type hints: {missing}"


def test_there_are_cores_to_check():
    assert len(CORES) > 20


def test_the_motion_validator_is_built_in_one_place():
    """Every check of a motion, a track or a point of water goes through a validator made by
    planning/setup.py: one place that knows how the water, the zones and the passing sides combine."""
    built = []
    for path in _modules():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "MotionValidator":
                built.append(path.relative_to(SRC).as_posix())
    assert built == ["garrt_planner/garrt_planner/planning/setup.py"]


MAX_MODULE_LINES = 450
MAX_FUNCTION_LINES = 70


@pytest.mark.parametrize("path", list(_modules()), ids=lambda p: p.relative_to(SRC).as_posix())
def test_modules_and_functions_stay_short(path):
    """A module longer than MAX_MODULE_LINES or a function longer than MAX_FUNCTION_LINES holds more
    than one job: split it along its seam."""
    text = path.read_text()
    assert len(text.splitlines()) <= MAX_MODULE_LINES, f"{path.name}: {len(text.splitlines())} lines"
    long = [
        f"{node.name} ({node.end_lineno - node.lineno + 1} lines)"
        for node in ast.walk(ast.parse(text))
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES
    ]
    assert not long, f"{path.name}: functions over {MAX_FUNCTION_LINES} lines: {long}"


def _module_name(path: Path) -> str:
    return ".".join(path.relative_to(SRC / path.relative_to(SRC).parts[0]).with_suffix("").parts)


def _top_level_imports(path: Path, known: set[str]) -> set[str]:
    """The package modules a module imports when it is loaded (not inside functions or TYPE_CHECKING)."""
    names = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return {name.removesuffix(".__init__") for name in names} & known


def test_no_module_imports_itself_through_others():
    """The import graph of the packages' modules (as loaded) has no circle."""
    paths = {_module_name(p).removesuffix(".__init__"): p for p in _modules()}
    graph = {name: _top_level_imports(path, set(paths)) - {name} for name, path in paths.items()}
    done: set[str] = set()

    def circle_from(name: str, stack: list[str]) -> list[str] | None:
        if name in stack:
            return stack[stack.index(name) :] + [name]
        if name in done:
            return None
        for imported in sorted(graph[name]):
            found = circle_from(imported, [*stack, name])
            if found:
                return found
        done.add(name)
        return None

    circles = [c for c in (circle_from(name, []) for name in sorted(graph)) if c]
    assert not circles, f"import circles: {circles[0]}"
