"""Office World 1: CAT-RL's 27x27 office map with four distinct corner rooms.

:func:`step` is the pure, deterministic step function over explicit state; :class:`OfficeWorld1Env`
is the Gymnasium wrapper (which draws the slip), registered as ``symseed/OfficeWorld1-v0``.
"""

from __future__ import annotations

from symseed.envs.office_world import DELIVERY_REWARD, OfficeWorldEnv, Transition, office_step

#: CAT-RL's cells of its 27x27 map, as (row, col)
COFFEE = (6, 12)
MAIL = (10, 8)
OFFICE = (15, 18)
OFFICES = ((OFFICE, DELIVERY_REWARD),)


def step(row: int, col: int, has_coffee: int, has_mail: int, action: int) -> Transition:
    """One deterministic move; returns ``(row', col', has_coffee', has_mail', reward, done)``."""
    return office_step(row, col, has_coffee, has_mail, action, COFFEE, MAIL, OFFICES)


class OfficeWorld1Env(OfficeWorldEnv):
    """Office World 1: fetch coffee and mail and deliver them to the office.

    ## Description
    A 27 x 27 grid of 9 x 9 rooms of 3 x 3 cells (CAT-RL's 27x27 office map). Walls run between
    rooms with a door in the middle of every wall, except that the four corner rooms are
    distinct: each has a single door, on its side facing the neighbouring room of the same room
    row (see :mod:`symseed.envs.office_world`). A move into a wall or off the grid leaves the
    agent in place. The coffee is at (6, 12), the mail at (10, 8), the office at (15, 18) (CAT-RL's
    cells, as (row, col)); the agent starts at (2, 1), in the top-left corner room. Stepping on
    the coffee (mail) cell picks it up; reaching the office holding both is the delivery.
    The pure step function is :func:`symseed.envs.office_world_1.step`. The shortest
    deterministic delivery (slip=0) from the start takes 42 steps.

    ## Action Space
    ``Discrete(4)``: 0 up (row - 1), 1 down (row + 1), 2 left (col - 1), 3 right (col + 1). With
    probability ``slip`` (constructor argument, default 0.2 as CAT-RL) the action is replaced by
    one of the two perpendicular ones, 50/50; the slip is drawn from ``self.np_random`` before
    the deterministic step, and ``info["action"]`` is the action actually applied. ``slip=0.0``
    makes the environment deterministic: ``gym.make("symseed/OfficeWorld1-v0", slip=0.0)``.

    ## Observation Space
    ``Box([0, 0, 0, 0], [26, 26, 1, 1], float32)``: the state (row, col, has_coffee, has_mail).
    The state (``env.unwrapped.state``) is that tuple of Python ints, all integer variables:
    row, col in 0..26 and has_coffee, has_mail in 0..1.

    ## Rewards
    Sparse: 1000 for the delivery, 0 for every other step.

    ## Starting State
    (2, 1, 0, 0) (CAT-RL's fixed start), or any state in the bounds given with
    ``reset(options={"state": (row, col, has_coffee, has_mail)})``.

    ## Episode End
    Termination: the delivery; ``info["is_success"]`` is True exactly then (every step carries
    it). Truncation: after 500 steps (CAT-RL's cap for its 27x27 map).

    ## Version History
    * v0: initial version.
    """

    ENV_NAME = "OfficeWorld1-v0"
    SHORTEST_DELIVERY_STEPS = 42
    OFFICES = OFFICES
    _transition = staticmethod(step)
