"""planner_node as a managed node (real processes, lifecycle_msgs services): every transition, what each
state holds on the graph, and a bad parameter failing configure with its reason."""

from __future__ import annotations

import os
import signal
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from lifecycle_msgs.srv import GetState
from test_faults_planner import Traffic, load, start_nodes

from garrt_msgs.msg import NavigableArea, WaypointSequence
from ros_harness import change_state, lifecycle_state, set_parameters

pytestmark = pytest.mark.integration
QUIET_S = 2.0  # how long a node that must not plan is watched


def wait_for_lifecycle_services(probe, timeout_s: float = 60.0) -> None:
    """The node process is up (its start may take a while on a loaded machine)."""
    client = probe.node.create_client(GetState, "/planner_node/get_state")
    probe.spin_until(client.service_is_ready, timeout_s, "planner_node's lifecycle services")
    probe.node.destroy_client(client)


def state(probe) -> str:
    return lifecycle_state(probe, "planner_node")


def transition(probe, label: str) -> bool:
    return change_state(probe, "planner_node", label)


def graph(probe) -> dict[str, int]:
    node = probe.node
    services = {name for name, _ in node.get_service_names_and_types()}
    return {
        "waypoints": node.count_publishers("/waypoints"),
        "plan": node.count_publishers("/plan"),
        "own_ship/state": node.count_subscribers("/own_ship/state"),
        "ais/reports": node.count_subscribers("/ais/reports"),
        "plan_path": int("/plan_path" in services),
        "compute_evasive_path": int("/compute_evasive_path/_action/send_goal" in services),
    }


def wait_for_graph(probe, expected: dict[str, int]) -> None:
    """Up to 30 s: a node of an earlier test that was killed stays on the graph until its lease ends."""
    try:
        probe.spin_until(lambda: graph(probe) == expected, 30.0, f"the graph to show {expected}")
    except TimeoutError as timeout:
        raise AssertionError(f"{timeout}; it shows {graph(probe)}") from None


# What each state holds: publishers from configure to cleanup, the rest only while active.
ACTIVE = {"waypoints": 1, "plan": 1, "own_ship/state": 1, "ais/reports": 1, "plan_path": 1,
          "compute_evasive_path": 1}  # fmt: skip
INACTIVE = {**ACTIVE, "own_ship/state": 0, "ais/reports": 0, "plan_path": 0, "compute_evasive_path": 0}
UNCONFIGURED = {**INACTIVE, "waypoints": 0, "plan": 0}


def quiet(traffic: Traffic) -> None:
    """Publish own ship and targets for QUIET_S: no plan may come."""
    before = len(traffic.plans)
    end = time.monotonic() + QUIET_S
    while time.monotonic() < end:
        traffic.step()
    assert len(traffic.plans) == before, [p.message for p in traffic.plans[before:]]


def success(plan: WaypointSequence) -> bool:
    return plan.status == WaypointSequence.SUCCESS


def test_every_lifecycle_transition(launch, probe):
    scenario = load()
    _, planner = start_nodes(launch, scenario, activate=False)
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    wait_for_lifecycle_services(probe)
    assert state(probe) == "unconfigured"
    traffic = Traffic(probe, scenario, area)
    wait_for_graph(probe, UNCONFIGURED)

    assert transition(probe, "configure") and state(probe) == "inactive"
    wait_for_graph(probe, INACTIVE)
    quiet(traffic)

    assert transition(probe, "activate") and state(probe) == "active"
    wait_for_graph(probe, ACTIVE)
    traffic.until(success)

    assert transition(probe, "deactivate") and state(probe) == "inactive"
    wait_for_graph(probe, INACTIVE)
    quiet(traffic)

    assert transition(probe, "activate")
    traffic.until(success, after_ns=traffic.now_ns())  # planning resumes

    assert transition(probe, "deactivate")
    assert transition(probe, "cleanup") and state(probe) == "unconfigured"
    wait_for_graph(probe, UNCONFIGURED)

    # Configured afresh (the chart and tracks were freed): it gets the latched chart again and plans.
    assert transition(probe, "configure")
    assert transition(probe, "activate")
    traffic.until(success, after_ns=traffic.now_ns())

    assert transition(probe, "shutdown") and state(probe) == "finalized"
    wait_for_graph(probe, UNCONFIGURED)
    assert planner.alive, planner.output()


def test_a_bad_parameter_fails_configure_with_the_reason_until_it_is_set_right(launch, probe):
    scenario = load()
    _, planner = start_nodes(launch, scenario, activate=False, sampler="uniform")
    statuses = probe.collect(DiagnosticArray, "/diagnostics")

    def refused() -> bool:
        return any("configure failed" in s.message for m in statuses for s in m.status)

    wait_for_lifecycle_services(probe)
    assert not transition(probe, "configure")
    probe.spin_until(refused, 30.0, "planner_node to say why it does not configure")
    message = next(s.message for m in statuses for s in m.status if "configure failed" in s.message)
    assert "sampler must be one of triangulation, rejection; got 'uniform'" in message
    assert state(probe) == "unconfigured"

    assert set_parameters(probe, "planner_node", sampler="rejection")[0].successful
    assert transition(probe, "configure")
    assert transition(probe, "activate")
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    plan = Traffic(probe, scenario, area).until(success)
    assert plan.encounter == WaypointSequence.HEAD_ON
    assert planner.alive, planner.output()


@pytest.mark.parametrize(("name", "value"), [("max_iterations", 0), ("w1", 1)])
def test_a_start_up_value_of_the_wrong_type_or_range_ends_the_process_with_the_reason(launch, name, value):
    planner = launch("garrt_planner", "planner_node", activate=False, parameters={name: value})
    assert planner.process.wait(timeout=30) == 2
    output = planner.output()
    assert "error: " in output and name in output, output


def test_stop_signals_in_quick_succession_still_end_the_process_cleanly(launch, probe):
    """launch sends SIGINT, then SIGTERM after its deadline; a signal that lands in the clean-up must
    not kill the process by that signal."""
    planner = launch("garrt_planner", "planner_node", activate=False)
    wait_for_lifecycle_services(probe)
    for sig in (signal.SIGINT, signal.SIGINT, signal.SIGTERM):
        os.killpg(planner.process.pid, sig)
        time.sleep(0.05)
    assert planner.process.wait(timeout=30) == 0, planner.output()
