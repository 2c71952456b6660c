"""The planner's Status and Encounter enums are the constants of garrt_msgs/WaypointSequence, both ways:
every constant of the message has its enum member of the same name and value, and no member is extra."""

from __future__ import annotations

import re
from pathlib import Path

from garrt_planner.encounter.colregs import Encounter
from garrt_planner.planning.planner import Status

MESSAGE = Path(__file__).resolve().parents[2] / "src" / "garrt_msgs" / "msg" / "WaypointSequence.msg"
CONSTANT = re.compile(r"^uint8\s+([A-Z_]+)=(\d+)", re.MULTILINE)


def _constants() -> dict[str, int]:
    return {name: int(value) for name, value in CONSTANT.findall(MESSAGE.read_text())}


def test_status_and_encounter_are_the_message_constants():
    constants = _constants()
    enums = {m.name: int(m) for m in Status} | {m.name: int(m) for m in Encounter}
    assert len(enums) == len(Status) + len(Encounter)  # no name in both enums
    assert enums == constants


def test_the_message_defines_both_groups():
    constants = _constants()
    assert {"SUCCESS", "NO_PATH", "STAND_ON"} <= set(constants) and {"HEAD_ON", "OVERTAKEN"} <= set(constants)
