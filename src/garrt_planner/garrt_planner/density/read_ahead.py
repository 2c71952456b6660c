"""Reading ahead on threads: the items of an iterator produced ahead by a background thread, and
pieces read a few at a time and handed on in their order."""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from queue import Full, Queue
from typing import TypeVar

from garrt_ais_sim.ais.source import AisPiece

READERS = 2  # pieces read at once by one process (the machines have 2 cores and more)
T = TypeVar("T")


def prefetched(items: Iterator[T], depth: int = 2) -> Iterator[T]:
    """The items of an iterator, produced up to `depth` ahead by a background thread.

    pyarrow parses a CSV chunk without the interpreter lock, so the next block is read while this
    one is binned. An error in the producer is raised here; closing this generator stops it.
    """
    queue: Queue = Queue(depth)
    stop = threading.Event()
    done = object()

    def produce() -> None:
        try:
            for item in items:
                while not stop.is_set():
                    try:
                        queue.put((item, None), timeout=0.1)
                        break
                    except Full:
                        continue
                if stop.is_set():
                    return
        except BaseException as error:  # handed to the consumer
            queue.put((done, error))
            return
        queue.put((done, None))

    thread = threading.Thread(target=produce, daemon=True)
    thread.start()
    try:
        while True:
            item, error = queue.get()
            if error is not None:
                raise error
            if item is done:
                return
            yield item
    finally:
        stop.set()


def in_order(read: Callable[[AisPiece], T], pieces: Sequence[AisPiece]) -> Iterator[tuple[AisPiece, T]]:
    """(piece, read(piece)) in the pieces' order, READERS pieces read at a time on threads: one
    piece's block building and binning hold the interpreter while the other's are parsed."""
    with ThreadPoolExecutor(READERS) as pool:
        running: deque = deque()
        for piece in pieces:
            running.append((piece, pool.submit(read, piece)))
            if len(running) >= READERS:
                done, future = running.popleft()
                yield done, future.result()
        while running:
            done, future = running.popleft()
            yield done, future.result()
