"""Running a node process until SIGINT or SIGTERM, and shutting it down cleanly.

rclpy's own SIGTERM handling can leave a MultiThreadedExecutor mid-wait ("failed to initialize wait
set"); turning SIGTERM into KeyboardInterrupt and spinning in short `spin_once` steps ends cleanly.
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, MultiThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions


def _raise_keyboard_interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def run_node(
    make_node: Callable[[], Node],
    args: list[str] | None = None,
    executor: Executor | None = None,
    threads: int = 2,
) -> int:
    """Create the node, spin it until interrupted, then destroy it and shut rclpy down.

    Without an executor it spins on a MultiThreadedExecutor of `threads` threads. A parameter given
    at start-up with the wrong type or out of its range ends the process with exit code 2 and a
    one-line reason."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.SIGINT)
    signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
    executor = executor or MultiThreadedExecutor(num_threads=threads)
    node = None
    code = 0
    try:
        node = make_node()
        executor.add_node(node)
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.2)
    except KeyboardInterrupt:
        pass
    except ParameterException as error:
        print(f"error: {error}", file=sys.stderr, flush=True)
        code = 2
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code
