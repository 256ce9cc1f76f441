"""``engine.libimpl.patched``: while an analysis runs, every module it is given sees the models
of the functions it imported (``from math import cos``) and of ``float``, and gets its own back
afterwards. (Pins the loop ruff's B020 flagged in ``patched``: its comprehension's ``g``
shadowed the loop's ``g``, harmlessly, since a comprehension has its own scope.)"""

from __future__ import annotations

import builtins
import math

from symseed.engine.libimpl import patched


def test_every_given_module_sees_the_models_and_gets_its_own_back():
    cos = math.cos
    first, second = {"cos": cos}, {"c": cos, "other": 1}
    with patched([first, second]):
        model = first["cos"]
        assert model is not cos and second["c"] is model and math.cos is model
        assert model(0.0) == 1.0  # on plain values a model behaves like the original
        # (this module is patched too: here the name float is the model as well)
        assert first["float"] is not builtins.float and second["float"] is first["float"]
        assert second["other"] == 1
    assert first == {"cos": cos} and second == {"c": cos, "other": 1} and math.cos is cos
