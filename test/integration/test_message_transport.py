"""Every garrt_msgs message crosses a process boundary (DDS, CDR) and arrives intact."""

from __future__ import annotations

import math

import numpy as np
import pytest

import garrt_msgs.msg

MESSAGE_TYPES = [getattr(garrt_msgs.msg, name) for name in dir(garrt_msgs.msg) if not name.startswith("_")]
PRIMITIVE_RANGES = {
    "uint8": (0, 255),
    "uint16": (0, 65535),
    "uint32": (0, 2**32 - 1),
    "uint64": (0, 2**62),
    "int32": (-(2**31), 2**31 - 1),
}


def _value(field_type: str, rng: np.random.Generator):
    """A random value of a rosidl field type (nested messages filled recursively)."""
    if field_type.startswith("sequence<"):
        inner = field_type[len("sequence<") : -1]
        return [_value(inner, rng) for _ in range(int(rng.integers(1, 5)))]
    if field_type in ("double", "float"):
        return (
            float(np.float32(rng.normal(0.0, 1e3))) if field_type == "float" else float(rng.normal(0.0, 1e5))
        )
    if field_type == "boolean":
        return bool(rng.integers(0, 2))
    if field_type == "string":
        return "".join(rng.choice(list("abcdefghij KLMNOP-_:/"), size=int(rng.integers(0, 30))))
    if field_type in PRIMITIVE_RANGES:
        low, high = PRIMITIVE_RANGES[field_type]
        return int(rng.integers(low, high, endpoint=True))
    package, _, name = field_type.partition("/")
    module = __import__(f"{package}.msg", fromlist=[name])
    return _filled(getattr(module, name)(), rng)


def _filled(message, rng: np.random.Generator):
    for field, field_type in message.get_fields_and_field_types().items():
        value = _value(field_type, rng)
        if field_type.startswith("sequence<") and field_type[9:-1] in ("double", "float"):
            value = np.asarray(value, dtype=np.float32 if "float>" in field_type else np.float64)
        setattr(message, field, value)
    return message


def _as_plain(message):
    """Nested dict/list form for comparison (arrays to lists)."""
    if hasattr(message, "get_fields_and_field_types"):
        return {f: _as_plain(getattr(message, f)) for f in message.get_fields_and_field_types()}
    if isinstance(message, (list, tuple)) or hasattr(message, "tolist"):
        return [_as_plain(v) for v in (message.tolist() if hasattr(message, "tolist") else message)]
    return message


def test_every_message_type_is_covered():
    names = {t.__name__ for t in MESSAGE_TYPES}
    assert {
        "Waypoint",
        "WaypointSequence",
        "VesselState",
        "VesselStateArray",
        "NavigableArea",
        "DensityGrid",
        "AisReport",
    } <= names


@pytest.mark.integration
@pytest.mark.parametrize("msg_type", MESSAGE_TYPES, ids=lambda t: t.__name__)
def test_message_crosses_process_boundary(msg_type, launch, probe):
    relay = launch(None, "message_relay.py")
    sent = _filled(msg_type(), np.random.default_rng(sum(map(ord, msg_type.__name__))))
    sent_nan = msg_type.__name__ in ("VesselState", "AisReport")
    if sent_nan:  # unknown values travel as NaN
        sent.heading = math.nan
    publisher = probe.node.create_publisher(msg_type, f"/relay/in/{msg_type.__name__}", 10)
    received = probe.collect(msg_type, f"/relay/out/{msg_type.__name__}")
    probe.wait_for_subscribers(publisher)

    def arrived() -> bool:
        if not received:
            publisher.publish(sent)  # repeat until the relay's publisher has matched ours
        return bool(received)

    probe.spin_until(arrived, 20.0, f"{msg_type.__name__} back from the relay")
    assert relay.alive, relay.output()
    got, want = _as_plain(received[0]), _as_plain(sent)
    if sent_nan:
        assert math.isnan(got.pop("heading")) and math.isnan(want.pop("heading"))
    assert got == want
