"""Habits that keep the code healthy, checked: the ROS-free cores never import rclpy or a node
module, and their public functions carry type hints."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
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
}


def _modules():
    for package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
        yield from sorted((SRC / package / package).glob("*.py"))


def _imported(tree: ast.AST) -> set[str]:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def _is_ros_side(path: Path, tree: ast.AST) -> bool:
    """Nodes and the modules that translate for them (messages, markers, runtime) may use ROS."""
    return any(name.split(".")[0] in ROS_MODULES for name in _imported(tree))


CORES = [p for p in _modules() if not _is_ros_side(p, ast.parse(p.read_text()))]


@pytest.mark.parametrize("path", CORES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_core_modules_import_no_node_module(path):
    tree = ast.parse(path.read_text())
    nodes = sorted(name for name in _imported(tree) if name.endswith("_node"))
    assert not nodes, f"{path.name} (a ROS-free core) imports node modules {nodes}"


@pytest.mark.parametrize("path", CORES, ids=lambda p: f"{p.parent.name}/{p.name}")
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
