"""The launch files without launch_ros (not installable here): they compile, every Node names an entry
point its package declares, every parameter file exists in config/, and every parameter set there is
one the node declares."""

from __future__ import annotations

import ast
import importlib
import py_compile
import re
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
LAUNCH_DIR = REPO / "src" / "garrt_planner" / "launch"
LAUNCH_FILES = sorted(LAUNCH_DIR.glob("*.launch.py"))
ROS_PARAMETERS = {"use_sim_time"}  # declared by rclpy for every node


def _entry_points(package: str) -> dict[str, str]:
    """executable -> module of a package's console_scripts in setup.py."""
    text = (REPO / "src" / package / "setup.py").read_text()
    return dict(re.findall(r'"(\w+) = ([\w.]+):main"', text))


def _nodes(path: Path) -> list[dict]:
    """The keyword arguments of every Node(...) call, constants only, plus the .yaml names it passes."""
    nodes = []
    for call in ast.walk(ast.parse(path.read_text())):
        if isinstance(call, ast.Call) and getattr(call.func, "id", None) == "Node":
            keywords = {k.arg: k.value for k in call.keywords}
            files = [
                c.value
                for c in ast.walk(call)
                if isinstance(c, ast.Constant) and str(c.value).endswith(".yaml")
            ]
            nodes.append({
                "package": keywords["package"].value,
                "executable": keywords["executable"].value,
                "parameter_files": files,
            })  # fmt: skip
    return nodes


def _declared_parameters(module: str) -> set[str]:
    """The names of the ParameterSpec entries a node module declares (its PARAMETERS list)."""
    return {spec.name for spec in importlib.import_module(module).PARAMETERS}


def test_the_suite_and_the_simulation_have_launch_files():
    assert {p.name for p in LAUNCH_FILES} >= {"garrt.launch.py", "sim.launch.py"}


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda p: p.name)
def test_launch_file_compiles_and_defines_a_description(path, tmp_path):
    py_compile.compile(str(path), cfile=str(tmp_path / "launch.pyc"), doraise=True)
    functions = {f.name for f in ast.parse(path.read_text()).body if isinstance(f, ast.FunctionDef)}
    assert "generate_launch_description" in functions


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda p: p.name)
def test_nodes_name_declared_entry_points_and_existing_parameter_files(path):
    nodes = _nodes(path)
    assert nodes
    for node in nodes:
        entry_points = _entry_points(node["package"])
        assert node["executable"] in entry_points, f"{path.name}: {node} not in {sorted(entry_points)}"
        assert node["parameter_files"], f"{path.name}: {node['executable']} has no parameter file"
        declared = _declared_parameters(entry_points[node["executable"]]) | ROS_PARAMETERS
        for name in node["parameter_files"]:
            config = REPO / "config" / name
            assert config.is_file(), f"{path.name} names {name}, missing from config/"
            sections = yaml.safe_load(config.read_text())
            parameters = sections[node["executable"]]["ros__parameters"]
            unknown = set(parameters) - declared
            assert not unknown, f"config/{name}: {sorted(unknown)} are not parameters of {node['executable']}"


def test_the_simulation_includes_the_suite():
    text = (LAUNCH_DIR / "sim.launch.py").read_text()
    included = re.findall(r'"(\w+\.launch\.py)"', text)
    assert included == ["garrt.launch.py"] and (LAUNCH_DIR / included[0]).is_file()
    executables = {n["executable"] for n in _nodes(LAUNCH_DIR / "sim.launch.py")}
    assert executables == {"own_ship_node", "traffic_node"}
