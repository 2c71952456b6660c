"""COLREGs sectors, CPA/TCPA and risk, and the closed-form target tests against dense sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from garrt_planner.encounter.colregs import ColregsParameters, Encounter, SideRule, assess, classify
from garrt_planner.encounter.kinematics import TargetSet, Vessel, cpa_tcpa
from garrt_planner.encounter.target_domain import (
    domain_semi_axes,
    edges_enter_domains,
    points_in_domains,
    semi_axes_of,
)

OWN = Vessel(0.0, 0.0, 0.0, 6.0, 180.0)  # northbound at 6 m/s


def at(bearing_deg: float, distance: float, course_deg: float, speed: float) -> Vessel:
    b = math.radians(bearing_deg)
    return Vessel(distance * math.sin(b), distance * math.cos(b), math.radians(course_deg), speed, 150.0, 9)


@pytest.mark.parametrize(
    ("target", "encounter"),
    [
        (at(0.0, 3000.0, 180.0, 5.0), Encounter.HEAD_ON),
        (at(10.0, 3000.0, 190.0, 5.0), Encounter.HEAD_ON),
        (at(10.0, 3000.0, 215.0, 5.0), Encounter.CROSSING_GIVE_WAY),  # 35 deg off reciprocal
        (at(45.0, 3000.0, 270.0, 5.0), Encounter.CROSSING_GIVE_WAY),  # from starboard
        (at(100.0, 3000.0, 300.0, 5.0), Encounter.CROSSING_GIVE_WAY),  # 100 deg: still before the beam + 22.5
        (at(-45.0, 3000.0, 90.0, 5.0), Encounter.CROSSING_STAND_ON),  # from port
        (at(0.0, 1000.0, 0.0, 3.0), Encounter.OVERTAKING),  # slower ship ahead, same course
        (at(180.0, 1000.0, 0.0, 9.0), Encounter.OVERTAKEN),  # faster ship astern
        (at(130.0, 1000.0, 330.0, 9.0), Encounter.OVERTAKEN),  # 130 deg: abaft own beam + 22.5
    ],
)
def test_classification_by_bearing_and_course(target, encounter):
    assert classify(OWN, target) == encounter


def test_overtaking_sector_is_the_rule_13_limit():
    params = ColregsParameters()
    assert params.overtaking_sector_deg == 112.5
    inside = Vessel(0.0, 0.0, 0.0, 8.0, 180.0)
    ahead = at(0.0, 1000.0, 0.0, 3.0)
    assert classify(inside, ahead) == Encounter.OVERTAKING
    # own ship 110 deg off the target's bow (before 22.5 deg abaft its beam): a crossing, not overtaking
    target = Vessel(0.0, 1000.0, math.radians(250.0), 3.0, 150.0)
    assert classify(inside, target) != Encounter.OVERTAKING


def test_cpa_tcpa_of_a_head_on_pass():
    target = Vessel(200.0, 5000.0, math.pi, 4.0, 150.0)
    dcpa, tcpa = cpa_tcpa(OWN, target)
    assert dcpa == pytest.approx(200.0) and tcpa == pytest.approx(500.0)
    assert cpa_tcpa(OWN, Vessel(100.0, 0.0, 0.0, 6.0, 100.0)) == pytest.approx(
        (100.0, 0.0)
    )  # no relative motion


def test_risk_uses_the_named_thresholds():
    near = at(0.0, 3000.0, 180.0, 5.0)
    far_aside = Vessel(5000.0, 3000.0, math.pi, 5.0, 150.0)  # DCPA 5 km
    opening = Vessel(0.0, -3000.0, math.pi, 5.0, 150.0)  # astern and opening: TCPA < 0
    assessments = assess(OWN, [near, far_aside, opening])
    assert [a.at_risk for a in assessments] == [True, False, False]
    assert [a.encounter for a in assessments] == [Encounter.HEAD_ON, Encounter.NONE, Encounter.NONE]
    tight = assess(OWN, [near], ColregsParameters(tcpa_max_s=100.0))
    assert not tight[0].at_risk


coordinate = st.floats(-3000.0, 3000.0)


@settings(max_examples=60, deadline=None)
@given(
    st.tuples(coordinate, coordinate, coordinate, coordinate),
    st.floats(0.0, 2.0 * math.pi),
    st.floats(0.0, 8.0),
    st.floats(0.0, 500.0),
    st.floats(1.0, 600.0),
)
def test_domain_closed_form_matches_dense_sampling(edge, course, speed, t0, duration):
    target = Vessel(0.0, 0.0, course, speed, 200.0)
    targets = TargetSet([target])
    start, end = np.array(edge[:2]), np.array(edge[2:])
    a, b = targets.body_motion(start[None], end[None], np.array([t0]), np.array([t0 + duration]))
    exact = bool(edges_enter_domains(a, b, semi_axes_of(targets))[0, 0])
    s = np.linspace(0.0, 1.0, 4001)
    points = start + s[:, None] * (end - start)
    body = targets.body_points(points, t0 + s * duration)
    semi = np.array([domain_semi_axes(target)])
    q = ((body[0] / semi[0]) ** 2).sum(axis=1)
    if q.min() < 0.999:  # clearly inside at a sample
        assert exact
    if q.min() > 1.001:  # clearly outside everywhere (samples are dense: 4001 per edge)
        assert not exact
    assert points_in_domains(body, semi)[0].any() == (q.min() < 1.0)


@settings(max_examples=60, deadline=None)
@given(
    st.tuples(coordinate, coordinate, coordinate, coordinate),
    st.floats(0.0, 2.0 * math.pi),
    st.sampled_from([0, 1]),
)
def test_side_rule_closed_form_matches_dense_sampling(edge, course, axis):
    target = Vessel(100.0, -50.0, course, 4.0, 150.0)
    targets = TargetSet([target])
    start, end = np.array(edge[:2]), np.array(edge[2:])
    a, b = targets.body_motion(start[None], end[None], np.array([0.0]), np.array([300.0]))
    rule = SideRule(0, crossing_axis=axis, sign=-1.0)
    exact = bool(rule.violated(a[0], b[0])[0])
    s = np.linspace(0.0, 1.0, 20001)
    body = targets.body_points(start + s[:, None] * (end - start), 300.0 * s)[0]
    crossing, other = body[:, axis], body[:, 1 - axis]
    changes = np.flatnonzero(np.sign(crossing[:-1]) != np.sign(crossing[1:]))
    if len(changes) and abs(other[changes[0]]) > 1.0:
        assert exact == (other[changes[0]] > 0.0)
    if not len(changes) and abs(crossing).min() > 1.0:
        assert not exact
