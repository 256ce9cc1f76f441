"""A callee in another module, bound the usual ways (``from math import ...``, ``float``)."""

from math import atan2, hypot

import numpy as np


def heading(y, x):
    return atan2(y, x)


def distance(x, y):
    return float(hypot(x, y))


def as_float32(x):
    return np.float32(x)
