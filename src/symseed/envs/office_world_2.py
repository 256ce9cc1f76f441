"""Office World 2: Office World 1 with the office farthest from the start.

:func:`step` is the pure, deterministic step function over explicit state; :class:`OfficeWorld2Env`
is the Gymnasium wrapper (which draws the slip), registered as ``symseed/OfficeWorld2-v0``.
"""

from __future__ import annotations

from symseed.envs.office_world import DELIVERY_REWARD, OfficeWorldEnv, Transition, office_step
from symseed.envs.office_world_1 import COFFEE, MAIL

#: the cell farthest from the start (2, 1): 51 moves away, tied with (24, 26)
OFFICE = (26, 26)
OFFICES = ((OFFICE, DELIVERY_REWARD),)


def step(row: int, col: int, has_coffee: int, has_mail: int, action: int) -> Transition:
    """One deterministic move; returns ``(row', col', has_coffee', has_mail', reward, done)``."""
    return office_step(row, col, has_coffee, has_mail, action, COFFEE, MAIL, OFFICES)


class OfficeWorld2Env(OfficeWorldEnv):
    """Office World 2: deliver coffee and mail to an office at the far end of the grid.

    ## Description
    Office World 1 (same grid, walls, corner rooms, coffee (6, 12), mail (10, 8) and start
    (2, 1); see :class:`symseed.envs.office_world_1.OfficeWorld1Env`) with the office moved to
    the cell farthest from the start: (26, 26), the far corner of the bottom-right corner room,
    51 moves from the start (tied with (24, 26); the grid corner is chosen). Stepping on the
    coffee (mail) cell picks it up; reaching the office holding both is the delivery. The pure
    step function is :func:`symseed.envs.office_world_2.step`. The shortest deterministic
    delivery (slip=0) from the start takes 59 steps.

    ## Action Space
    Office World 1's: ``Discrete(4)``, 0 up, 1 down, 2 left, 3 right, each replaced with
    probability ``slip`` (default 0.2) by a perpendicular one (``slip=0.0``: deterministic).

    ## Observation Space
    Office World 1's: the state (row, col, has_coffee, has_mail) as a ``Box([0, 0, 0, 0],
    [26, 26, 1, 1], float32)``, integer variables.

    ## Rewards
    Sparse: 1000 for the delivery, 0 for every other step.

    ## Starting State
    Office World 1's: (2, 1, 0, 0), or a state given with ``reset(options={"state": ...})``.

    ## Episode End
    Termination: the delivery; ``info["is_success"]`` is True exactly then. Truncation: after
    500 steps.

    ## Version History
    * v0: initial version.
    """

    ENV_NAME = "OfficeWorld2-v0"
    SHORTEST_DELIVERY_STEPS = 59
    OFFICES = OFFICES
    _transition = staticmethod(step)
