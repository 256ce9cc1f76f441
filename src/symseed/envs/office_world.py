"""The Office World grid shared by Office World 1, 2 and 3 (after CAT-RL's 27x27 office map).

The grid has 27 x 27 cells: 9 x 9 rooms of 3 x 3 cells. Walls run between rooms; every wall has
a door in its middle cell, except that each of the four corner rooms has a single door, on its
side facing the neighbouring room of the same room row (the vertical doors of the corner rooms,
between room rows 0|1 and 7|8 in room columns 0 and 8, are closed). A move into a wall or off the
grid leaves the agent in place.

:func:`move` decides walls by arithmetic on (row, col) (``%`` by 3 and comparisons, no lookup
keyed by the cell), so that symbolic execution splits the grid into a few classes of cells
rather than cell by cell. The variants (one module each) define their cells and a pure ``step``;
:class:`OfficeWorldEnv` is their shared Gymnasium wrapper, which draws the slip.
"""

from __future__ import annotations

import numbers
from typing import Any, ClassVar, TypeAlias

from gymnasium import spaces

from symseed.envs.base import StepResult, SymseedEnv
from symseed.envs.spec import StateSpec

SIZE = 27  # cells per side of the grid
ROOM = 3  # cells per side of a room
LAST = SIZE - 1
UP, DOWN, LEFT, RIGHT = 0, 1, 2, 3
#: the start cell (CAT-RL's), in the top-left corner room, with no coffee and no mail
START = (2, 1, 0, 0)
DELIVERY_REWARD = 1000.0
DEFAULT_SLIP = 0.2

STATE_SPEC = StateSpec(
    names=("row", "col", "has_coffee", "has_mail"),
    low=(0, 0, 0, 0),
    high=(LAST, LAST, 1, 1),
    integer=(True, True, True, True),
)


def _corner_door(boundary: int, col: int) -> bool:
    """Is the door in the wall above cell row ``boundary`` (a multiple of 3), column col, closed?

    Only called on door cells (col % 3 == 1): closed between room rows 0|1 and 7|8 in the
    corner room columns 0 and 8.
    """
    return (boundary == ROOM or boundary == SIZE - ROOM) and (col == 1 or col == LAST - 1)


def move(row: int, col: int, action: int) -> Cell:
    """The cell reached from (row, col) by a deterministic move (0 up, 1 down, 2 left, 3 right)."""
    if action == UP:
        if row % ROOM != 0:  # not the top row of a room: no wall above
            return row - 1, col
        if row == 0 or col % ROOM != 1 or _corner_door(row, col):
            return row, col
        return row - 1, col
    if action == DOWN:
        if row % ROOM != ROOM - 1:
            return row + 1, col
        if row == LAST or col % ROOM != 1 or _corner_door(row + 1, col):
            return row, col
        return row + 1, col
    if action == LEFT:
        if col % ROOM != 0:
            return row, col - 1
        if col == 0 or row % ROOM != 1:
            return row, col
        return row, col - 1
    if action == RIGHT:
        if col % ROOM != ROOM - 1:
            return row, col + 1
        if col == LAST or row % ROOM != 1:
            return row, col
        return row, col + 1
    raise ValueError(f"Office World: action {action!r} is not 0 up, 1 down, 2 left or 3 right")


def perpendicular(action: int, coin: int) -> int:
    """The action perpendicular to ``action``, the first (coin 0) or the second (coin 1)."""
    return (LEFT if action < LEFT else UP) + coin


def office_step(row: int, col: int, has_coffee: int, has_mail: int, action: int, coffee: Cell,
                mail: Cell, offices: Offices) -> Transition:
    """The deterministic Office World transition, for the given cells.

    Returns ``(row', col', has_coffee', has_mail', reward, terminated)``: the agent moves (see
    :func:`move`); arriving at an office with both coffee and mail (held before the move) is a
    delivery, which pays that office's reward and ends the episode; otherwise arriving at the
    coffee or mail cell picks it up, and the reward is 0.
    """
    row, col = move(row, col, action)
    for (office_row, office_col), reward in offices:
        if has_coffee == 1 and has_mail == 1 and row == office_row and col == office_col:
            return row, col, has_coffee, has_mail, reward, True
    if row == coffee[0] and col == coffee[1]:
        has_coffee = 1
    if row == mail[0] and col == mail[1]:
        has_mail = 1
    return row, col, has_coffee, has_mail, 0.0, False


class OfficeWorldEnv(SymseedEnv):
    """Shared wrapper of the Office Worlds (not registered itself).

    Subclasses set ``ENV_NAME``, ``SHORTEST_DELIVERY_STEPS`` and ``_transition``, the variant's
    pure step function as a ``staticmethod``: ``(row, col, has_coffee, has_mail, action) ->
    (row', col', has_coffee', has_mail', reward, terminated)``.
    """

    STATE_SPEC = STATE_SPEC
    MAX_EPISODE_STEPS = 500  # CAT-RL's cap for its 27x27 map
    SHORTEST_DELIVERY_STEPS: ClassVar[int]
    # The slip only replaces the chosen action by another one, so the deterministic step's paths
    # (over every action) are the paths of the slippery one too.
    PARTITION_KWARGS: ClassVar[dict[str, Any]] = {"slip": 0.0}
    _transition: ClassVar[staticmethod[[int, int, int, int, int], Transition]]

    def __init__(self, slip: float = DEFAULT_SLIP) -> None:
        super().__init__()
        if isinstance(slip, bool) or not isinstance(slip, numbers.Real) or not 0.0 <= slip <= 1.0:
            raise ValueError(f"{self.ENV_NAME}: slip must be a probability in [0, 1], got {slip!r}")
        self.slip: float = float(slip)
        self.action_space: spaces.Discrete = spaces.Discrete(4)

    #: the variant's offices, ((row, col), reward) pairs
    OFFICES: ClassVar[Offices] = ()

    def _start_state(self) -> tuple[int, int, int, int]:
        return START

    @classmethod
    def is_terminal(cls, state: tuple[float | int, ...]) -> bool:
        """At an office holding coffee and mail: only a delivery (the episode's end) gets there."""
        row, col, has_coffee, has_mail = state
        return has_coffee == 1 and has_mail == 1 and any(
            (row, col) == cell for cell, _reward in cls.OFFICES)

    def step(self, action: Any) -> StepResult:
        action = self._discrete_action(action)
        # The slip is drawn here, before the pure (deterministic) step function.
        if self.slip > 0.0 and self.np_random.random() < self.slip:
            action = perpendicular(action, int(self.np_random.integers(2)))
        row, col, has_coffee, has_mail = self.state
        row, col, has_coffee, has_mail, reward, terminated = self._transition(
            row, col, has_coffee, has_mail, action
        )
        self.state = (row, col, has_coffee, has_mail)
        success = terminated and reward == DELIVERY_REWARD
        info = {"is_success": success, "action": action}
        return self._obs(), reward, terminated, False, info


# The types of the cells and transitions, down here: the lines above are part of what an analysis
# reports (a random draw is named after its line, draw0_random_office_world_L144; a raise gives
# its line), so they stay where they are.

#: a cell, (row, col)
Cell: TypeAlias = tuple[int, int]
#: a variant's offices: (cell, reward) pairs
Offices: TypeAlias = tuple[tuple[Cell, float], ...]
#: what a variant's step returns: (row', col', has_coffee', has_mail', reward, terminated)
Transition: TypeAlias = tuple[int, int, int, int, float, bool]
