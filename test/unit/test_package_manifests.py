"""Every package.xml lists what its package imports, so `colcon build` and `rosdep install` on a
ROS 2 Jazzy install bring in everything the nodes need."""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
PYTHON_PACKAGES = ["garrt_enc", "garrt_ais_sim", "garrt_planner"]

# Python imports -> rosdep keys (a "-pip" key where Debian/Ubuntu have no package).
ROSDEP_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "shapely": "python3-shapely",
    "pyproj": "python3-pyproj",
    "matplotlib": "python3-matplotlib",
    "yaml": "python3-yaml",
    "pyogrio": "python3-pyogrio-pip",
    "triangle": "python3-triangle-pip",
    "KDEpy": "python3-kdepy-pip",
    "pyais": "python3-pyais-pip",
    "rosbags": "python3-rosbags-pip",
    "pyarrow": "python3-pyarrow",
    "dask": "python3-dask",
    "numba": "python3-numba",
}


def _imports(package: str) -> set[str]:
    names = set()
    for path in (SRC / package / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names - set(sys.stdlib_module_names) - {package}


def _declared(package: str) -> set[str]:
    root = ET.parse(SRC / package / "package.xml").getroot()
    return {e.text for e in root if e.tag in ("depend", "exec_depend", "build_depend")}


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_package_xml_declares_every_import(package):
    declared = _declared(package)
    missing = sorted(
        ROSDEP_KEYS.get(name, name)
        for name in _imports(package)
        if ROSDEP_KEYS.get(name, name) not in declared
    )
    assert not missing, f"{package}/package.xml lacks <exec_depend> for: {missing}"


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_package_xml_declares_nothing_unused(package):
    imported = {ROSDEP_KEYS.get(name, name) for name in _imports(package)}
    unused = sorted(_declared(package) - imported - {"python3-pytest"})
    assert not unused, f"{package}/package.xml declares dependencies it never imports: {unused}"


def test_dependencies_point_one_way():
    """garrt_msgs <- garrt_enc <- garrt_ais_sim <- garrt_planner: never backwards."""
    order = ["garrt_enc", "garrt_ais_sim", "garrt_planner"]
    for k, package in enumerate(order):
        backwards = _imports(package) & set(order[k + 1 :])
        assert not backwards, f"{package} imports {backwards}, which depend on it"
