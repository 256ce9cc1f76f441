"""Safari Car, written as the paper's equations (1)-(2) in plain Python.

    symseed partition examples/safari.py:step --state p=-1.2:2.4 --state v=-0.07:0.07 --action a=0,1,2
"""

import math

F = 0.001  # engine force
G = 0.0025  # gravity


def step(p, v, a):
    if p <= 0.6:
        v = v + (a - 1) * F - G * math.cos(3 * p)
    else:
        v = v + (a - 1) * F - G * math.cos(3 * (p - 1.8))
    v = min(max(v, -0.07), 0.07)
    p = p + v
    if p <= -1.2:
        p, v = -1.2, 0.0
    if p >= 2.4:
        p = 2.4
    if p == 2.4:
        reward = 1000.0
    elif 0.6 <= p <= 0.65:
        reward = 1.0
    else:
        reward = -1.0
    return p, v, reward, p >= 2.4
