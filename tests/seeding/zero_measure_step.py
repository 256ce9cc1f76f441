"""A tiny step function with zero-measure partitions (used by the seeding tests)."""


def step(p, v, a):
    if p == 0.6:  # the wall: a zero-measure partition
        return p, 0.0, -1.0
    if p + v == 1.0 and a == 1:  # a line: zero measure too
        return 1.0, v, 10.0
    if p > 0.3:
        return p + 0.01 * a, v, 0.0
    return p - 0.01, v, 0.0
