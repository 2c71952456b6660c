"""Running the simulated bridge: the node suite as processes, a recorder node, a clean stop.

The chart, density and planner nodes start first; once the navigable area (and the density grid,
when there is one) is out and the planner listens, traffic_node and then own_ship_node start, and
the simulated clock runs. A recorder node in this process keeps the own track, the targets, every
plan and the nodes' statuses until the own ship reaches the goal or the duration has passed; then
every process gets SIGINT (SIGTERM, SIGKILL after deadlines). Executables are found under
AMENT_PREFIX_PATH as `ros2 run` finds them: <prefix>/lib/<package>/<executable>.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from garrt_enc.area_message import from_message as area_from_message
from garrt_msgs.msg import DensityGrid as DensityGridMsg
from garrt_msgs.msg import NavigableArea, VesselState, VesselStateArray, WaypointSequence
from garrt_planner.bridge.record import PlanRecord, SimRecord
from garrt_planner.bridge.suite_setup import NodeLaunch, SimSetup
from garrt_planner.density.experience import experience_class
from garrt_planner.density.grid import DensityGrid
from garrt_planner.encounter.colregs import Encounter
from garrt_planner.nodes.density_message import from_message as grid_from_message
from garrt_planner.planning.planner import Status

LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
LATCHED_GRIDS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=16,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
CHART_TIMEOUT_S = 180.0  # wall time for the navigable area of a large chart
DENSITY_TIMEOUT_S = 300.0
DISCOVERY_TIMEOUT_S = 30.0  # discovery between processes sometimes takes 2-3 s; allow for load
STOP_TIMEOUT_S = 10.0
SPIN_BURST = 100  # callbacks taken after each wait for work
PROGRESS_PERIOD_S = 5.0  # wall seconds between progress lines
WALL_MARGIN = 2.0  # the run is abandoned after WALL_MARGIN x duration / rate + start-up of wall time
DOMAIN_RANGE = (201, 232)  # ROS_DOMAIN_ID picked when none is set (tests use 1-200)
LEVEL_NAMES = {DiagnosticStatus.OK: "OK", DiagnosticStatus.WARN: "WARN", DiagnosticStatus.ERROR: "ERROR",
               DiagnosticStatus.STALE: "STALE"}  # fmt: skip


def progress(message: str) -> None:
    print(f"garrt sim: {message}", file=sys.stderr, flush=True)


def find_executable(package: str, executable: str) -> Path:
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        path = Path(prefix) / "lib" / package / executable
        if prefix and path.is_file():
            return path
    raise FileNotFoundError(
        f"{package}/{executable} not found under AMENT_PREFIX_PATH: build the workspace (`make setup`) "
        "and source scripts/env.sh, or run ./garrt"
    )


def ros_environment(run_dir: Path) -> None:
    """This process's and the nodes' ROS environment: own domain unless set, discovery on this host."""
    if "ROS_DOMAIN_ID" not in os.environ:
        low, high = DOMAIN_RANGE
        os.environ["ROS_DOMAIN_ID"] = str(low + os.getpid() % (high - low + 1))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = (
        os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") or "LOCALHOST"
    )
    os.environ["ROS_LOG_DIR"] = str(run_dir / "logs" / "ros")


class NodeProcess:
    """One node executable as a child process in its own session, with its parameter file and log."""

    def __init__(self, launch: NodeLaunch, run_dir: Path) -> None:
        self.name = launch.executable
        params = run_dir / "params" / f"{self.name}.yaml"
        params.parent.mkdir(parents=True, exist_ok=True)
        params.write_text(yaml.safe_dump({"/**": {"ros__parameters": launch.parameters}}, sort_keys=False))
        self.log_path = run_dir / "logs" / f"{self.name}.log"
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        command = [
            str(find_executable(launch.package, launch.executable)),
            "--ros-args",
            "--params-file",
            str(params),
        ]
        with open(self.log_path, "wb") as log:
            self.process = subprocess.Popen(
                command, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
            )

    @property
    def alive(self) -> bool:
        return self.process.poll() is None

    def log_tail(self, lines: int = 8) -> str:
        return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])

    def signal(self, sig: int) -> None:
        if self.alive:
            os.killpg(self.process.pid, sig)


def stop_all(processes: list[NodeProcess]) -> tuple[dict[str, int], bool]:
    """SIGINT, then SIGTERM, then SIGKILL, each with a deadline; exit codes and whether any was killed."""
    killed = False
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        running = [p for p in processes if p.alive]
        if not running:
            break
        killed = killed or sig == signal.SIGKILL
        for process in reversed(running):
            process.signal(sig)
        deadline = time.monotonic() + STOP_TIMEOUT_S
        for process in running:
            try:
                process.process.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
    return {p.name: p.process.returncode for p in processes}, killed


class Recorder:
    """The node in this process that records what the simulation does."""

    def __init__(self, context: rclpy.Context, draught_m: float) -> None:
        self.node = Node(
            "garrt_sim_recorder",
            context=context,
            parameter_overrides=[Parameter("use_sim_time", value=True)],
        )
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.draught_m = draught_m
        self.own: list[tuple[float, ...]] = []
        self.targets: dict[int, list[tuple[float, ...]]] = {}
        self.plans: list[PlanRecord] = []
        self.statuses: dict[str, tuple[str, str]] = {}
        self.area = None
        self.grids: dict[float, DensityGrid] = {}
        self.density = None
        node = self.node
        node.create_subscription(VesselState, "own_ship/state", self._on_own, 1000)
        node.create_subscription(VesselStateArray, "targets", self._on_targets, 100)
        node.create_subscription(WaypointSequence, "waypoints", self._on_plan, LATCHED)
        node.create_subscription(NavigableArea, "navigable_area", self._on_area, LATCHED)
        node.create_subscription(DensityGridMsg, "density_grid", self._on_grid, LATCHED_GRIDS)
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 50)

    def _on_own(self, msg: VesselState) -> None:
        self.own.append((_seconds(msg.header.stamp), msg.north, msg.east, msg.course, msg.speed))

    def _on_targets(self, msg: VesselStateArray) -> None:
        for v in msg.vessels:
            self.targets.setdefault(int(v.mmsi), []).append(
                (_seconds(v.header.stamp), v.north, v.east, v.course, v.speed, v.length)
            )

    def _on_plan(self, msg: WaypointSequence) -> None:
        self.plans.append(
            PlanRecord(
                t=_seconds(msg.header.stamp),
                status=Status(msg.status).name,
                encounter=Encounter(msg.encounter).name,
                target_mmsi=int(msg.target_mmsi),
                waypoints=np.array([[w.north, w.east, w.acceptance_radius] for w in msg.waypoints]).reshape(
                    -1, 3
                ),
                message=msg.message,
                planning_time_s=msg.planning_time,
            )
        )

    def _on_area(self, msg: NavigableArea) -> None:
        self.area = area_from_message(msg)

    def _on_grid(self, msg: DensityGridMsg) -> None:
        grid = grid_from_message(msg)
        self.grids[grid.min_draught_m] = grid
        chosen = experience_class(self.grids, self.draught_m)
        self.density = self.grids[chosen.min_draught_m]  # the class the planner uses

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            self.statuses[status.name] = (LEVEL_NAMES.get(status.level, str(status.level)), status.message)

    def error_of(self, prefix: str) -> str | None:
        """The message of the node's status when it is ERROR."""
        for name, (level, message) in self.statuses.items():
            if name.startswith(prefix) and level == "ERROR":
                return message
        return None

    def spin(self, timeout_s: float = 0.05) -> None:
        """Wait up to timeout_s for work, then take every message waiting (the own ship alone sends
        5 x rate states a second)."""
        self.executor.spin_once(timeout_sec=timeout_s)
        for _ in range(SPIN_BURST):
            self.executor.spin_once(timeout_sec=0.0)

    def spin_until(
        self, done: Callable[[], bool], timeout_s: float, what: str, processes: list[NodeProcess]
    ) -> None:
        deadline = time.monotonic() + timeout_s
        while not done():
            _check_alive(processes)
            if time.monotonic() > deadline:
                raise RuntimeError(f"timed out after {timeout_s:.0f} s waiting for {what}")
            self.spin()

    def destroy(self) -> None:
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()


def _raise_keyboard_interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def _seconds(stamp) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec


def _check_alive(processes: list[NodeProcess]) -> None:
    for process in processes:
        if not process.alive:
            raise RuntimeError(
                f"{process.name} exited with code {process.process.returncode}; its log "
                f"({process.log_path}) ends:\n{process.log_tail()}"
            )


def run_simulation(setup: SimSetup, run_dir: Path) -> SimRecord:
    """Start the suite, run the encounter, stop everything; what was recorded."""
    ros_environment(run_dir)
    context = rclpy.Context()
    # Ctrl-C and SIGTERM end the run as KeyboardInterrupt: the nodes are still stopped, the report written.
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    previous_sigterm = signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
    recorder = Recorder(context, setup.scenario.own_ship.draught_m)
    processes: list[NodeProcess] = []
    wall_start = time.monotonic()
    reason = "not started"
    try:
        reason = _run(setup, run_dir, recorder, processes)
    except RuntimeError as error:
        reason = f"failed: {error}"
        progress(reason)
    except KeyboardInterrupt:
        reason = "interrupted"
        progress(reason)
    finally:
        progress("stopping the nodes")
        exit_codes, killed = stop_all(processes)
        recorder.destroy()
        rclpy.shutdown(context=context)
        signal.signal(signal.SIGTERM, previous_sigterm)
        fastdds = shutil.which("fastdds")
        if killed and fastdds:  # killed processes leave fastrtps_* segments in /dev/shm
            subprocess.run([fastdds, "shm", "clean"], capture_output=True, timeout=30, check=False)
    return SimRecord(
        own=np.array(recorder.own, float).reshape(-1, 5),
        targets={m: np.array(rows, float) for m, rows in recorder.targets.items()},
        plans=recorder.plans,
        statuses=recorder.statuses,
        area=recorder.area,
        density=recorder.density,
        stop_reason=reason,
        wall_s=time.monotonic() - wall_start,
        exit_codes=exit_codes,
        domain_id=int(os.environ["ROS_DOMAIN_ID"]),
    )


def _run(setup: SimSetup, run_dir: Path, recorder: Recorder, processes: list[NodeProcess]) -> str:
    node = recorder.node
    for launch in setup.infrastructure:
        processes.append(NodeProcess(launch, run_dir))
    progress(f"started {', '.join(p.name for p in processes)} (ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']})")

    def chart_ready() -> bool:
        error = recorder.error_of("enc_map_node")
        if error:
            raise RuntimeError(f"enc_map_node: {error}")
        return recorder.area is not None

    recorder.spin_until(chart_ready, CHART_TIMEOUT_S, "the navigable area", processes)
    progress(f"navigable area: {recorder.area.area_m2 / 1e6:.1f} km2")
    if any(p.executable == "density_node" for p in setup.infrastructure):

        def density_ready() -> bool:
            return recorder.density is not None or recorder.error_of("density_node") is not None

        recorder.spin_until(density_ready, DENSITY_TIMEOUT_S, "the density grid", processes)
        if recorder.density is None:
            progress(f"no density grid, planning without: {recorder.error_of('density_node')}")
        else:
            progress(f"density grid of {recorder.density.positions} AIS positions")
    recorder.spin_until(
        lambda: node.count_publishers("waypoints") > 0 and node.count_subscribers("own_ship/state") > 1,
        DISCOVERY_TIMEOUT_S,
        "planner_node",
        processes,
    )
    traffic, own_ship = setup.simulators
    processes.append(NodeProcess(traffic, run_dir))
    recorder.spin_until(
        lambda: node.count_publishers("ais/reports") > 0, DISCOVERY_TIMEOUT_S, "traffic_node", processes
    )
    processes.append(NodeProcess(own_ship, run_dir))
    recorder.spin_until(lambda: bool(recorder.own), DISCOVERY_TIMEOUT_S, "the own ship", processes)
    progress(f"simulating up to {setup.duration_s:.0f} s at {setup.rate:g} x real time")
    return _sail(setup, recorder, processes)


def _sail(setup: SimSetup, recorder: Recorder, processes: list[NodeProcess]) -> str:
    """Spin until the goal is reached or the duration is over; the reason the run ended."""
    goal = setup.goal_local
    wall_limit = time.monotonic() + WALL_MARGIN * setup.duration_s / setup.rate + DISCOVERY_TIMEOUT_S
    next_progress = time.monotonic() + PROGRESS_PERIOD_S
    while True:
        recorder.spin()
        _check_alive(processes)
        t, north, east = recorder.own[-1][:3]
        elapsed = t - setup.start_s
        to_goal = float(np.hypot(east - goal[0], north - goal[1]))
        if to_goal <= setup.arrival_radius_m:
            progress(f"goal reached at t = {elapsed:.0f} s")
            return "goal reached"
        if elapsed >= setup.duration_s:
            progress(f"duration of {setup.duration_s:.0f} s over, {to_goal:.0f} m short of the goal")
            return "duration over"
        if time.monotonic() > wall_limit:
            raise RuntimeError(
                f"the simulated clock fell behind: t = {elapsed:.0f} s after the wall-time limit"
            )
        if time.monotonic() >= next_progress:
            next_progress += PROGRESS_PERIOD_S
            last = recorder.plans[-1].status if recorder.plans else "none yet"
            progress(
                f"t = {elapsed:.0f} s, {to_goal / 1000:.2f} km to the goal, {len(recorder.plans)} plan(s), last {last}"
            )
