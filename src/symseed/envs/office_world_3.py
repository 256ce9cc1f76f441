"""Office World 3: two offices, a near one paying little (a local optimum) and a far one.

:func:`step` is the pure, deterministic step function over explicit state; :class:`OfficeWorld3Env`
is the Gymnasium wrapper (which draws the slip), registered as ``symseed/OfficeWorld3-v0``.
"""

from __future__ import annotations

from symseed.envs import office_world_1, office_world_2
from symseed.envs.office_world import DELIVERY_REWARD, OfficeWorldEnv, Transition, office_step
from symseed.envs.office_world_1 import COFFEE, MAIL

#: the reward of a delivery to the near office (Office World 1's)
LOCAL_REWARD = 100.0
NEAR_OFFICE = office_world_1.OFFICE
FAR_OFFICE = office_world_2.OFFICE
OFFICES = ((FAR_OFFICE, DELIVERY_REWARD), (NEAR_OFFICE, LOCAL_REWARD))


def step(row: int, col: int, has_coffee: int, has_mail: int, action: int) -> Transition:
    """One deterministic move; returns ``(row', col', has_coffee', has_mail', reward, done)``."""
    return office_step(row, col, has_coffee, has_mail, action, COFFEE, MAIL, OFFICES)


class OfficeWorld3Env(OfficeWorldEnv):
    """Office World 3: two offices; the near one is a local optimum, the far one the global one.

    ## Description
    Office Worlds 1 and 2 combined: the same grid, walls, corner rooms, coffee (6, 12), mail
    (10, 8) and start (2, 1), with both offices: the near office of Office World 1 at (15, 18),
    whose delivery pays 100 (the local optimum), and the far office of Office World 2 at
    (26, 26), whose delivery pays 1000 (the global optimum). Either delivery ends the episode.
    The pure step function is :func:`symseed.envs.office_world_3.step`. The shortest
    deterministic delivery (slip=0) from the start takes 59 steps to the far office (the
    success) and 42 steps to the near one.

    ## Action Space, Observation Space, Starting State
    Office World 1's (:class:`symseed.envs.office_world_1.OfficeWorld1Env`): four moves, each
    slipping to a perpendicular one with probability ``slip`` (default 0.2); the state
    (row, col, has_coffee, has_mail) as its observation; the start (2, 1, 0, 0).

    ## Rewards
    Sparse: 1000 for a delivery to the far office, 100 for a delivery to the near office, 0 for
    every other step.

    ## Episode End
    Termination: a delivery to either office. ``info["is_success"]`` is True only for the
    delivery to the far office (the global optimum). Truncation: after 500 steps.

    ## Version History
    * v0: initial version.
    """

    ENV_NAME = "OfficeWorld3-v0"
    SHORTEST_DELIVERY_STEPS = 59
    #: the shortest deterministic delivery to the near office (the local optimum)
    SHORTEST_LOCAL_DELIVERY_STEPS = 42
    OFFICES = OFFICES
    _transition = staticmethod(step)
