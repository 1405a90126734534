"""Who is at fault in a collision: the robot's state and the closing velocities at contact onset.

Passive safety (Macek et al. 2009; Bouraine et al. 2012) asks that *if* a collision happens,
the robot is at rest: a robot that stops cannot be blamed for a pedestrian walking into it.
:func:`classify_contact` reads the instant a contact begins:

- ``robot_moving``: the robot's planar speed is above ``moving_speed`` (m/s);
- ``closer``: who closed the gap — along the line of centres ``u`` (robot → obstacle), the
  robot approaches at ``v_robot·u`` and the obstacle at ``−v_obstacle·u``; the larger closing
  speed closed it (``"robot"`` on a tie, where both are 0 too: a contact that nothing closed).

The robot's velocity is the one it entered the tick of the contact's onset with (the episode
loop's ``entering``): the MuJoCo robot's base velocity when that tick's control was applied,
the point robot's commanded step. (Its velocity at the end of that tick, read before, held the
push of the obstacle: a pedestrian walking into a robot at rest shoved it at up to 1.4 m/s
within the 20 ms tick, and the robot counted as moving away at that speed.)

A benchmark then reports ``collided %`` (any contact) and ``collided while moving %`` (a
contact that began while the robot was moving: the robot's own share).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

MOVING_SPEED = 0.05
"""m/s: above this planar speed the robot counts as moving when a contact begins."""


@dataclass(frozen=True)
class ContactFault:
    """The circumstances of one contact at its onset (speeds in m/s)."""

    robot_moving: bool
    closer: Literal["robot", "obstacle"]
    robot_closing: float
    """The robot's velocity along the line of centres, towards the obstacle."""
    obstacle_closing: float
    """The obstacle's velocity along the line of centres, towards the robot."""
    robot_speed: float

    def as_dict(self) -> dict[str, object]:
        return {"robot_moving": self.robot_moving, "closer": self.closer,
                "robot_closing": self.robot_closing, "obstacle_closing": self.obstacle_closing,
                "robot_speed": self.robot_speed}


def classify_contact(robot_xy, robot_velocity, obstacle_xy, obstacle_velocity=(0.0, 0.0), *,
                     moving_speed: float = MOVING_SPEED) -> ContactFault:
    """The :class:`ContactFault` of a contact between the robot at ``robot_xy`` moving at
    ``robot_velocity`` and an obstacle at ``obstacle_xy`` moving at ``obstacle_velocity``
    (a static obstacle: 0), all planar (2,)."""
    p_r = np.asarray(robot_xy, dtype=np.float64).reshape(2)
    v_r = np.asarray(robot_velocity, dtype=np.float64).reshape(2)
    v_o = np.asarray(obstacle_velocity, dtype=np.float64).reshape(2)
    line = np.asarray(obstacle_xy, dtype=np.float64).reshape(2) - p_r
    dist = float(np.hypot(*line))
    u = line / dist if dist > 0 else np.zeros(2)
    robot_closing = float(v_r @ u)
    obstacle_closing = float(-(v_o @ u))
    speed = float(np.hypot(*v_r))
    return ContactFault(robot_moving=speed > moving_speed,
                        closer="robot" if robot_closing >= obstacle_closing else "obstacle",
                        robot_closing=robot_closing, obstacle_closing=obstacle_closing,
                        robot_speed=speed)
