"""The collision-fault classifier: moving or at rest at contact onset, and who closed the gap."""

from __future__ import annotations

import numpy as np
import pytest

from maapf_mj.faults import MOVING_SPEED, classify_contact


def test_a_robot_driving_into_a_static_cylinder_is_at_fault():
    f = classify_contact([0.0, 0.0], [0.5, 0.0], [0.5, 0.0])
    assert f.robot_moving and f.closer == "robot"
    assert f.robot_closing == pytest.approx(0.5) and f.obstacle_closing == 0.0


def test_a_pedestrian_walking_into_a_robot_at_rest():
    f = classify_contact([0.0, 0.0], [0.0, 0.0], [0.4, 0.3], [-1.6, -1.2])
    assert not f.robot_moving and f.closer == "obstacle"
    assert f.obstacle_closing == pytest.approx(2.0)


def test_a_fast_pedestrian_closes_the_gap_on_a_moving_robot():
    # the robot drives at 0.5 m/s at 90° to the line of centres: it closes nothing
    f = classify_contact([0.0, 0.0], [0.0, 0.5], [0.5, 0.0], [-3.0, 0.0])
    assert f.robot_moving and f.closer == "obstacle" and f.robot_closing == pytest.approx(0.0)


def test_head_on_the_faster_one_closed_the_gap():
    assert classify_contact([0, 0], [0.5, 0], [1, 0], [-0.3, 0]).closer == "robot"
    assert classify_contact([0, 0], [0.3, 0], [1, 0], [-0.5, 0]).closer == "obstacle"


def test_a_robot_driving_away_is_not_the_closer_even_when_moving():
    f = classify_contact([0, 0], [-0.4, 0.0], [0.4, 0.0], [-1.0, 0.0])
    assert f.robot_moving and f.closer == "obstacle" and f.robot_closing < 0


@pytest.mark.parametrize("speed", [0.0, MOVING_SPEED, MOVING_SPEED + 1e-6])
def test_moving_means_strictly_above_the_threshold(speed):
    direction = np.array([0.6, 0.8])
    assert classify_contact([0, 0], speed * direction, [1, 0]).robot_moving is (speed > MOVING_SPEED)


def test_the_threshold_is_a_parameter():
    assert not classify_contact([0, 0], [0.1, 0], [1, 0], moving_speed=0.2).robot_moving
