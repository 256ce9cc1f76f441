"""No line of the table is wider than the terminal, however long the target's name: rich
folded a title word longer than the width (the old table did), so must the plain lines."""

from __future__ import annotations

import io

from rich.cells import cell_len

import symseed
from symseed.cli.partition import print_table

from symseed_testkit import module_from_source

SOURCE = """
def step(x, y):
    if x > 0.3 or y > 0.3:
        return 1
    return 2
"""


def test_a_long_target_name_is_folded_to_the_width(tmp_path):
    mod = module_from_source(tmp_path, SOURCE,
                             "a_module_with_an_extremely_long_name_to_test_title_wrapping")
    r = symseed.partition(mod.step, state={"x": (0.0, 1.0), "y": (0.0, 1.0)})
    for width in (40, 60):
        buf = io.StringIO()
        print_table(r, out=buf, width=width)
        too_wide = [l for l in buf.getvalue().splitlines() if cell_len(l.rstrip()) > width]
        assert not too_wide, (width, too_wide)


def wide(x):
    if x > 0.5:
        return ("中文 字符 中文 字符 中文 字符", "中文 字符 中文 字符 中文 字符", "中文 字符 中文 字符")
    return "ok"


def test_wide_characters_in_a_cell_wrap_to_the_column():
    """East Asian characters take two cells: wrapping them by ``len`` overflows the column."""
    r = symseed.partition(wide, state={"x": (0.0, 1.0)})
    for width in (60, 70, 80):
        buf = io.StringIO()
        print_table(r, out=buf, width=width)
        too_wide = [l for l in buf.getvalue().splitlines() if cell_len(l.rstrip()) > width]
        assert not too_wide, (width, too_wide)
