"""Safari Car, the paper's equations (1)-(2), as a step function file to partition:

    symseed partition examples/safari.py:step --state p=-1.2:2.4 --state v=-0.07:0.07 --action a=0,1,2

The step is the package's own, ``symseed.envs.safari_car.step`` (the dynamics of
``symseed/SafariCar-v0``, plain Python: if/else, ``math.cos``, ``min``/``max``), so that the
example and the environment are one source. A file of your own needs nothing from symseed: any
module-level function of the state and action values is a target, e.g.

    def step(p, v, a):
        v = min(max(v + (a - 1) * F - G * math.cos(3 * p), -0.07), 0.07)
        ...
        return p, v, reward, done
"""

from symseed.envs.safari_car import F, G, step

__all__ = ["F", "G", "step"]
