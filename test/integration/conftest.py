"""Fixtures for integration tests with real ROS 2 node processes."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest

from ros_harness import REPO, NodeProcess, Probe, bring_up, executable

# One DDS domain per test run, discovery on this machine only, ROS logs inside the tree. Set at import,
# before any rclpy context exists in this process or in the node processes it starts.
os.environ["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 200)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
os.environ["ROS_LOG_DIR"] = str(REPO / "log" / "test-ros")

rclpy = pytest.importorskip("rclpy", reason="integration tests need rclpy: run them through `make test`")


@pytest.fixture(scope="session")
def ros_context():
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.shutdown(context=context)
    fastdds = shutil.which("fastdds")
    if fastdds:  # processes killed mid-run leave fastrtps_* segments in /dev/shm
        subprocess.run([fastdds, "shm", "clean"], capture_output=True, timeout=30, check=False)


@pytest.fixture
def probe(ros_context):
    probe = Probe(ros_context)
    yield probe
    probe.destroy()


@pytest.fixture
def launch(tmp_path, probe):
    """launch(package, name, parameters=None, remappings=None, activate=True) -> a running NodeProcess.

    A managed node (MANAGED_NODES) is configured and activated before it is returned, unless
    `activate=False`. `package` may also be None with `name` a Python script of the test tree
    (a test tool node).
    """
    from garrt_planner.bridge.suite_setup import MANAGED_NODES

    started: list[NodeProcess] = []

    def start(package: str | None, name: str, activate: bool = True, **kwargs) -> NodeProcess:
        if package is None:
            program, name = (
                [sys.executable, str(REPO / "test" / "integration" / name)],
                name.removesuffix(".py"),
            )
        else:
            program = [str(executable(package, name))]
        process = NodeProcess(program, name, tmp_path, **kwargs)
        started.append(process)
        if activate and name in MANAGED_NODES:
            bring_up(probe, process)
        return process

    yield start
    for process in reversed(started):
        process.stop()
