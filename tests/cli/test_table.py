"""The table ``symseed partition`` prints: exact witnesses, the legend of shared subexpressions
before the partitions that use it, no number broken at any width, each conjunct once; and the
one-line reasons of ``--quiet``, ``--version``."""

from __future__ import annotations

import io
import re

import pytest
from hypothesis import given, settings, strategies as st
from rich.cells import cell_len

import symseed
from symseed.cli import main
from symseed.cli.partition import print_table
from symseed.cli.text_table import table_lines, wrapped

from symseed_testkit import REPO, SAFARI_ACTION, SAFARI_STATE, module_from_source

NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[+-]?\d+)?(?![\w.])")


def rendered(result, width: int) -> str:
    buf = io.StringIO()
    print_table(result, out=buf, width=width)
    return buf.getvalue()


@pytest.fixture(scope="module")
def safari(tmp_path_factory):
    mod = module_from_source(tmp_path_factory.mktemp("table"), (REPO / "examples" / "safari.py").read_text(),
                             "table_safari")
    return symseed.partition(mod.step, state=SAFARI_STATE, action=SAFARI_ACTION)


def narrow_window(x):
    return 1 if 0.6 < x < 0.6000000001 else 0


def test_a_witness_is_printed_exactly():
    """Six significant digits would print 0.6 beside 'x > 0.6'."""
    r = symseed.partition(narrow_window, state={"x": (0.0, 1.0)})
    inside = [p for p in r.partitions if p.returns == 1]
    assert len(inside) == 1
    w = inside[0].witness["x"]
    assert 0.6 < w < 0.6000000001 and f"{w:.6g}" == "0.6"
    for width in (80, 200):
        text = rendered(r, width)
        assert f"x={w!r}" in text
        assert not re.search(r"x=0\.6(?![0-9])", text)


@pytest.mark.parametrize("width", [50, 60, 80, 100, 120, 160])
def test_no_number_is_broken_at_any_width(safari, width):
    wide = rendered(safari, 100_000)
    text = rendered(safari, width)
    assert max(cell_len(line) for line in text.splitlines()) <= width
    assert sorted(set(NUMBER.findall(text))) == sorted(set(NUMBER.findall(wide)))
    for p in safari.partitions:
        for k, v in p.witness.items():
            assert f"{k}={v!r}" in text, (width, p.id, k)


def test_the_legend_comes_before_its_first_use(safari):
    for width in (80, 200):
        text = rendered(safari, width)
        legend = re.findall(r"^  (e\d+) = ", text, flags=re.M)
        assert legend, text[:500]
        for name in legend:
            defined = re.search(rf"^  {name} = ", text, flags=re.M).start()
            used = [m.start() for m in re.finditer(rf"\b{name}\b", text)]
            assert min(used) == defined + 2, (width, name)


def repeats(x):
    if x > 0.5:
        x = x + 0.0
    if x > 0.5:
        return 1
    return 0


def test_a_conjunct_is_printed_once():
    r = symseed.partition(repeats, state={"x": (0.0, 1.0)})
    text = rendered(r, 200)
    assert "x > 0.5 && x > 0.5" not in text and "x <= 0.5 && x <= 0.5" not in text
    rows = [line for line in text.splitlines() if "x > 0.5" in line or "x <= 0.5" in line]
    assert len(rows) == 2 and not any("&&" in line for line in rows), rows


# --------------------------------------------------------------------------- one-line outcomes


@pytest.fixture
def in_repo(monkeypatch):
    monkeypatch.chdir(REPO)


SAFARI_ARGS = ["examples/safari.py:step", "--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07",
               "--action", "a=0,1,2"]


def test_quiet_and_truncated_says_why_in_one_line(capsys, in_repo):
    code = main(["partition", *SAFARI_ARGS, "--max-paths", "3", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 1 and out == ""
    assert err.splitlines() == ["symseed: incomplete: stopped at --max-paths 3; 3 partitions found "
                                "(the JSON lists what is missing)"]


def test_quiet_with_unknown_paths_says_why_in_one_line(capsys, tmp_path):
    src = tmp_path / "loop.py"
    src.write_text("def step(x):\n    while x > 1:\n        x = x - 1\n    return 0\n")
    code = main(["partition", f"{src}:step", "--state", "x=0:20", "--max-depth", "3", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 1 and out == ""
    assert err.splitlines() == [
        "symseed: incomplete: 2 path condition(s) unknown (2 x path cut: more than 3 decisions on "
        "one path); 3 partitions found (the JSON lists what is missing)"]


def test_quiet_and_complete_prints_nothing(capsys, in_repo):
    code = main(["partition", *SAFARI_ARGS, "--quiet"])
    assert code == 0
    assert capsys.readouterr() == ("", "")


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out == f"symseed {symseed.__version__}\n"


def test_version_of_the_console_script_and_the_module():
    import subprocess
    import sys
    from pathlib import Path

    for cmd in ([str(Path(sys.executable).with_name("symseed"))], [sys.executable, "-m", "symseed.cli"]):
        proc = subprocess.run([*cmd, "--version"], capture_output=True, text=True, timeout=120)
        assert (proc.returncode, proc.stdout, proc.stderr) == (0, f"symseed {symseed.__version__}\n", "")


# --------------------------------------------------------------------------- the plain table


_word = st.text("abcxyz019.-=()", min_size=1, max_size=9)
_cell = st.lists(st.lists(_word, min_size=1, max_size=7).map(" ".join), min_size=1,
                 max_size=3).map("\n".join)


def _rich_table(title, headers, rows, widths, right) -> list[str]:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title, show_lines=False)
    for h, w, r in zip(headers, widths, right):
        table.add_column(h, justify="right" if r else "left", width=w)
    for row in rows:
        table.add_row(*row)
    buf = io.StringIO()
    Console(file=buf, width=10_000, highlight=False).print(table)
    return [line.rstrip() for line in buf.getvalue().splitlines()]


@settings(max_examples=150, deadline=None)
@given(data=st.data(), ncols=st.integers(1, 4), nrows=st.integers(0, 5))
def test_the_plain_table_draws_what_rich_draws(data, ncols, nrows):
    headers = data.draw(st.lists(_word, min_size=ncols, max_size=ncols))
    rows = data.draw(st.lists(st.lists(_cell, min_size=ncols, max_size=ncols), min_size=nrows,
                              max_size=nrows))
    right = data.draw(st.lists(st.booleans(), min_size=ncols, max_size=ncols))
    widths = [max(len(w) for c in col for w in c.split()) + data.draw(st.integers(0, 12))
              for col in zip(headers, *rows)]
    title = data.draw(st.sampled_from(["", "3 partitions of f.py:step"]))
    # (a title word wider than the table rich folds in its own way, its space carried to the
    # next line; the plain table folds too, within the width: test_table_width.py)
    widths[0] += max(0, len("partitions") - (sum(widths) + 3 * len(widths) + 1))
    ours = [line.rstrip() for line in table_lines(title, headers, rows, widths, right)]
    assert ours == _rich_table(title or None, headers, rows, widths, right)


@settings(max_examples=200, deadline=None)
@given(words=st.lists(_word, min_size=1, max_size=40), width=st.integers(1, 30))
def test_wrapping_at_single_spaces_is_textwrap_s(words, width):
    import textwrap

    line = " ".join(words)
    expected = textwrap.wrap(line, width=width, break_long_words=False, break_on_hyphens=False)
    assert wrapped(line, width) == (expected if len(line) > width else [line])


def noisy(x):
    if x > 0.5:
        return "a\tb\r\x07 [b]c[/b] :smile:"
    return "line one\nline two"


@pytest.mark.parametrize("width", [40, 200])
def test_control_characters_are_dropped_and_markup_is_text(width):
    """A returned string is printed as text: tabs expanded, control characters dropped (as rich
    did), no markup or emoji codes applied (rich applied them in table cells), within the width;
    in a block (narrow), a line break is a space, as textwrap filled it."""
    r = symseed.partition(noisy, state={"x": (0.0, 1.0)})
    text = rendered(r, width)
    assert "\t" not in text and "\r" not in text and "\x07" not in text
    assert "[b]c[/b]" in text and ":smile:" in text
    assert max(cell_len(line) for line in text.splitlines()) <= width
    if width == 40:
        assert "partition 0: sat" in text and "line one line two" in text
