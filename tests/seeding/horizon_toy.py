"""A step whose k-step sets are known by hand (used by tests/seeding/test_horizon.py).

x in [0, 1]; action 1 adds 0.25, action 0 adds nothing; x reaching 1 is clamped there and ends
the episode (success). :data:`EXPECTED`: for each k, the plans that reach 1 at step k and not
before, and the start states they do it from, ``(low, high, high included)``. Action 0 at
x == 1 (a zero-measure partition) is the only 1-step plan with action 0.
"""


def step(x, a):
    x = x + 0.25 * a
    if x >= 1.0:
        x = 1.0
    return x, 1.0 if x >= 1.0 else 0.0, x >= 1.0


EXPECTED: dict[int, dict[tuple[int, ...], tuple[float, float, bool]]] = {
    1: {(0,): (1.0, 1.0, True), (1,): (0.75, 1.0, True)},
    2: {(0, 1): (0.75, 1.0, False), (1, 1): (0.5, 0.75, False)},
    3: {(0, 0, 1): (0.75, 1.0, False), (0, 1, 1): (0.5, 0.75, False),
        (1, 0, 1): (0.5, 0.75, False), (1, 1, 1): (0.25, 0.5, False)},
}
