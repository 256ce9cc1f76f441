"""The README's ``paper-budget`` results prose as a test: every estimate it quotes with an
interval, ``X [a, b]``, is one that ``symseed report`` wrote into the committed evidence.

The section runs from the paragraph "The `paper-budget` preset" to the next ``###`` heading;
the headline table inside it is tests/cli/test_readme.py's (it must equal headline.md). Each
quote must match, at the precision the README shows it, an estimate of
docs/results/paper-budget/comparisons.json: a mean at one ratio (``means``), a difference
against the base's 0% (``diff_vs_0``, the 95% interval) or the best mixture's difference with
the Bonferroni-widened interval (``best_vs_0_adjusted``), of a pair whose environment and
algorithm the README's bullet names. A whole number ending in zeros may be rounded to two
significant digits ("+640 [370, 860]" would quote 636.4 [372.1, 858.0] as well as 640.0). A bare
interval after a quote ("+3.4 [−5.6, 14.5] (..., [−8.6, 20.1] after the Bonferroni
widening)") is checked with that quote's point estimate.

The quotes of ``./run demo`` (fresh seeds 100-109) are checked against the committed demo
run, docs/results/demo/comparisons.json, instead (DEMO). UNCHECKED lists quotes no committed
file holds, each with why; it is empty: every quote of the section is checked.

The other results sections are checked the same way against their own folders (OTHER_SECTIONS):
"beyond the paper" bullet by bullet, each bullet against the folders BEYOND_BULLETS names for it
(a bullet it does not name fails), and "paper-quick" against docs/results/paper-quick/. A
folder's evidence is what ``symseed report`` and the folder's committed scripts wrote there:
the estimates of its ``comparisons.json``, every "X [a, b]" of a table row or code block of its
``.md`` files (strategies.md, td-error.md, report.md, the tables of notes.md that
extra_stats.py printed) and of its ``.txt`` script outputs (extra_stats.txt, widened.txt). A
bare interval there ("unwidened, k-step's [−354.2, −2.1]") is checked by its ends alone. OTHER_UNCHECKED lists quotes no
committed file holds, each with why. The paper-quick table must equal the committed
summary-compact.md.
"""

from __future__ import annotations

import functools
import json
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from symseed.experiments.stats import Estimate

from symseed_testkit import REPO

README_PATH = REPO / "README.md"
EVIDENCE = REPO / "docs" / "results" / "paper-budget" / "comparisons.json"
DEMO_EVIDENCE = REPO / "docs" / "results" / "demo" / "comparisons.json"
SECTION_START = "The `paper-budget` preset"

#: quotes of `./run demo`'s replication, checked against the committed demo run's comparisons
DEMO = frozenset({"+7.6 [2.8, 12.3]", "+2.7 [−0.8, 6.0]", "+550 [220, 810]"})

#: README text of a quote -> why no committed file can check it (none so far)
UNCHECKED: dict[str, str] = {}

#: how the README names each environment and algorithm of the grid
ENV_NAMES = {
    "CartPole-v1": "Cart Pole",
    "MountainCarContinuous-v0": "Mountain Car Continuous",
    "Pendulum-v1": "Pendulum",
    "symseed/BrakingCar-v0": "Braking Car",
    "symseed/BrakingCarContinuous-v0": "Braking Car Continuous",
    "symseed/SafariCar-v0": "Safari Car",
    "symseed/OfficeWorld1-v0": "Office World",
    "symseed/OfficeWorld2-v0": "Office World",
    "symseed/OfficeWorld3-v0": "Office World",
}
ALGO_NAMES = {"q-learning": "Q-learning", "cat-rl": "CAT-RL", "dqn": "DQN", "ppo": "PPO",
              "a2c": "A2C", "sac": "SAC", "td3": "TD3"}

NUM = r"[+\-−]?\d[\d,]*(?:\.\d+)?"
INTERVAL = re.compile(rf"(?:({NUM})\s+)?\[({NUM}),\s+({NUM})\]")


@dataclass(frozen=True)
class Quote:
    line: int
    text: str          # as the README shows it, on one line
    numbers: tuple[str, str, str]
    bullet: str        # the paragraph or bullet it stands in, on one line


@dataclass(frozen=True)
class Candidate:
    env_id: str
    algo: str
    what: str          # e.g. "standard/diff_vs_0/final_reward_standard/0.4"
    estimate: Estimate


def section(readme: str) -> tuple[str, int]:
    """The results section without the headline table (blanked, so offsets stay) and its
    offset in ``readme``."""
    start = readme.index(SECTION_START)
    end = readme.index("\n### ", start)
    text = readme[start:end]
    h0, h1 = text.index("<!-- headline:"), text.index("<!-- /headline -->")
    return text[:h0] + re.sub(r"[^\n]", " ", text[h0:h1]) + text[h1:], start


def quotes_in(readme: str, offset: int, text: str, bullet: str, carry: bool) -> list[Quote]:
    """The quotes of ``text``, which starts at ``offset`` of ``readme``, each with the bullet
    (a paragraph begun where ``bullet`` matches) it stands in. A bare interval takes the
    previous quote's value when ``carry`` (the widened interval of that quote), else none."""
    bullet_starts = [0] + [m.start() + 1 for m in re.finditer(bullet, text)]
    out = []
    last_value: str | None = None
    for m in INTERVAL.finditer(text):
        value, low, high = m.groups()
        one_line = " ".join(m.group(0).split())
        if value is None and carry:
            if last_value is None:
                continue
            value = last_value
            one_line = f"{value} {one_line}"
        last_value = value
        b0 = max(s for s in bullet_starts if s <= m.start())
        b1 = min((s for s in bullet_starts if s > m.start()), default=len(text))
        out.append(Quote(readme.count("\n", 0, offset + m.start()) + 1, one_line,
                         (value or "", low, high), " ".join(text[b0:b1].split())))
    return out


def quotes(readme: str) -> list[Quote]:
    text, offset = section(readme)
    return quotes_in(readme, offset, text, r"\n(?=- |\n)", carry=True)


@functools.cache
def number(shown: str) -> float:
    return float(shown.replace("−", "-").replace(",", "").replace("+", ""))


@functools.cache
def tolerance(shown: str) -> float:
    """How far a value may lie from ``shown`` and show as it: half a unit of its last decimal,
    or, for a whole number ending in zeros, of its second significant digit ("640" is 636.4
    or 640.0, "1,300" is 1,250 to 1,350)."""
    digits = shown.replace(",", "").lstrip("+-−")
    if "." in digits:
        unit = 10.0 ** -len(digits.split(".")[1])
    else:
        zeros = len(digits) - len(digits.rstrip("0")) if digits != "0" else 0
        unit = 10.0 ** min(zeros, max(0, len(digits) - 2))
    return unit / 2 + 1e-9


def agrees(shown: str, x: float) -> bool:
    return abs(number(shown) - x) <= tolerance(shown)


@functools.cache
def candidates(path: Path) -> dict[tuple[str, str], list[Candidate]]:
    """Every estimate of ``path``, by (environment, algorithm) (a file without bases, as
    paper-quick's, is of the uniform base)."""
    out: dict[tuple[str, str], list[Candidate]] = {}
    for p in json.loads(path.read_text())["pairs"]:
        def add(what: str, d: dict[str, float], p: dict[str, Any] = p) -> None:
            out.setdefault((p["env_id"], p["algo"]), []).append(
                Candidate(p["env_id"], p["algo"], f"{p.get('base', 'uniform')}/{what}",
                          Estimate(d["value"], d["low"], d["high"], d["level"], int(d["n"]))))
        for kind in ("means", "diff_vs_0"):
            for metric, per_ratio in p[kind].items():
                for ratio, d in per_ratio.items():
                    add(f"{kind}/{metric}/{ratio}", d)
        for metric, d in p["best_vs_0_adjusted"].items():
            add(f"best_vs_0_adjusted/{metric}/{p['best_mixture']}", d)
    return out


def matches(q: Quote, pool: dict[tuple[str, str], list[Candidate]]) -> Iterator[Candidate]:
    """The estimates ``q`` quotes, of the pairs its bullet names."""
    named = [(env, algo) for env, e in ENV_NAMES.items() if e in q.bullet
             for algo, a in ALGO_NAMES.items() if a in q.bullet]
    for key in named:
        for c in pool.get(key, ()):
            e = c.estimate
            if (agrees(q.numbers[0], e.value) and agrees(q.numbers[1], e.low)
                    and agrees(q.numbers[2], e.high)):
                yield c


def unmatched(readme: str, evidence: Path = EVIDENCE, demo: Path = DEMO_EVIDENCE
              ) -> list[str]:
    """One line per quote of ``readme``'s results section that no estimate matches."""
    pool, demo_pool = candidates(evidence), candidates(demo)
    bad = []
    for q in quotes(readme):
        if q.text in UNCHECKED:
            continue
        found = next(matches(q, demo_pool if q.text in DEMO else pool), None)
        if found is None:
            where = "the demo run" if q.text in DEMO else "paper-budget"
            bad.append(f"README.md:{q.line}: {q.text!r} matches no estimate of {where}")
    return bad


README = README_PATH.read_text()
QUOTES = quotes(README)


def test_the_section_has_quotes_to_check() -> None:
    assert len(QUOTES) > 50
    shown = {q.text for q in QUOTES}
    # the lists name quotes the README still makes
    assert shown >= DEMO, DEMO - shown
    assert shown >= set(UNCHECKED), set(UNCHECKED) - shown


def test_every_quoted_estimate_is_the_committed_evidence() -> None:
    bad = unmatched(README)
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("old, new", [
    ("+95.6 [95.1, 96.0]", "+95.6 [95.1, 96.1]"),       # an interval's end
    ("−614.1 [−1095.6, −111.5]", "−641.1 [−1095.6, −111.5]"),   # a point estimate
    ("+640 [370, 860]", "+650 [370, 860]"),             # rounded to 2 significant digits
    ("+7.6 [2.8, 12.3]", "+7.6 [2.8, 12.4]"),           # a demo quote
])
def test_an_altered_quote_is_caught(old: str, new: str) -> None:
    assert old in " ".join(README.split())
    altered = README.replace(old, new, 1)
    assert altered != README, old
    bad = unmatched(altered)
    assert any(new in b for b in bad), bad


def test_a_quote_of_the_wrong_pair_is_caught() -> None:
    # 0.28 [0.00, 0.58] is Office World 3 / CAT-RL's success at 0%; in the Pendulum bullet no
    # Office World pair is named, so it matches nothing there
    altered = README.replace("−4.6 [−47.9, 32.0]", "+0.28 [0.00, 0.58]", 1)
    assert any("+0.28 [0.00, 0.58]" in b for b in unmatched(altered))


# --- the other results sections: "beyond the paper" and "paper-quick" ---------------------------

RESULTS = REPO / "docs" / "results"
BEYOND = ("### beyond the paper", "\n### paper-quick")
PAPER_QUICK = ("### paper-quick", "\n## Benchmarks")

#: the start of each bullet of "beyond the paper" that quotes an interval -> the result folders
#: (under docs/results/) that hold its numbers
BEYOND_BULLETS: dict[str, tuple[str, ...]] = {
    "- **The environment's own start is the strong baseline": ("beyond",),
    "- **Scoring partitions by TD error": ("beyond",),
    "- **Deep k-step seeds do not change that**": ("beyond-deep", "beyond-deep/fixed"),
    "- **With CAT-RL on Safari Car no strategy helps": ("beyond-safari-catrl",),
    "- **On Office World 3 with CAT-RL": ("beyond-officeworld",),
    "- **On Office World 2 (CAT-RL, 5K)": ("beyond-officeworld",),
    "- **The k-step curriculum and the black-box reverse curriculum on the Office Worlds**":
        ("beyond-officeworld",),
    "- **The ratio chosen online by a bandit**": ("beyond-officeworld",),
    "- *FrozenLake8x8, where seeding wins:*": ("beyond-toytext",),
    "- *Where it loses:* the partition-based strategies": ("beyond-toytext",),
    "- **On MountainCar-v0 with Q-learning**": ("beyond-mountaincar",),
    "- **Deep k-step seeds on MountainCar-v0**":
        ("beyond-mountaincar-deep", "beyond-mountaincar-deep/fixed"),
    "- **On MountainCar-v0 with DQN": ("beyond-mountaincar-dqn",),
}

#: (section, README text of a quote) -> why no committed file can check it (none so far)
OTHER_UNCHECKED: dict[tuple[str, str], str] = {}

OTHER_SECTIONS = {"beyond": BEYOND, "paper-quick": PAPER_QUICK}


@dataclass(frozen=True)
class Shown:
    source: str        # folder/file
    value: float
    low: float
    high: float


@functools.cache
def folder_evidence(folder: str) -> tuple[Shown, ...]:
    """Every estimate that the committed files of docs/results/FOLDER show."""
    root = RESULTS / folder
    out = [Shown(f"{folder}/comparisons.json:{c.what}", c.estimate.value, c.estimate.low,
                 c.estimate.high)
           for pool in [candidates(root / "comparisons.json")] for cs in pool.values()
           for c in cs]
    for f in sorted(root.glob("*.md")) + sorted(root.glob("*.txt")):
        lines = f.read_text().splitlines()
        if f.suffix == ".md":        # tables and code blocks: what a script printed, not prose
            fenced = [i for i, line in enumerate(lines) if line.startswith("```")]
            inside = {i for a, b in zip(fenced[::2], fenced[1::2]) for i in range(a, b)}
            lines = [line for i, line in enumerate(lines) if line.startswith("|") or i in inside]
        for line in lines:
            for m in INTERVAL.finditer(line):
                if m.group(1) is not None:
                    out.append(Shown(f"{folder}/{f.name}", *(number(g) for g in m.groups())))
    return tuple(out)


def other_quotes(readme: str, bounds: tuple[str, str]) -> list[Quote]:
    """The quotes of the section from ``bounds[0]`` to ``bounds[1]``, a bare interval with an
    empty value; tables left out (the paper-quick table is checked whole)."""
    start = readme.index(bounds[0])
    text = readme[start:readme.index(bounds[1], start)]
    text = re.sub(r"(?m)^\|.*$", lambda m: " " * len(m.group(0)), text)
    return quotes_in(readme, start, text, r"\n(?=\s*- |\n)", carry=False)


def folders_of(name: str, q: Quote) -> tuple[str, ...] | None:
    if name == "paper-quick":
        return ("paper-quick",)
    named = [f for start, f in BEYOND_BULLETS.items() if q.bullet.startswith(start)]
    return named[0] if len(named) == 1 else None


def shows(q: Quote, e: Shown) -> bool:
    value, low, high = q.numbers
    return ((not value or agrees(value, e.value)) and agrees(low, e.low)
            and agrees(high, e.high))


def other_unmatched(readme: str) -> list[str]:
    """One line per quote of the other results sections that its folders do not show."""
    bad = []
    for name, bounds in OTHER_SECTIONS.items():
        for q in other_quotes(readme, bounds):
            if (name, q.text) in OTHER_UNCHECKED:
                continue
            folders = folders_of(name, q)
            if folders is None:
                bad.append(f"README.md:{q.line}: {q.text!r} stands in a bullet BEYOND_BULLETS "
                           f"does not name: {q.bullet[:70]!r}")
            elif not any(shows(q, e) for f in folders for e in folder_evidence(f)):
                bad.append(f"README.md:{q.line}: {q.text!r} matches no estimate of "
                           f"docs/results/{'|'.join(folders)}")
    return bad


def test_the_other_sections_have_quotes_to_check() -> None:
    counts = {name: len(other_quotes(README, b)) for name, b in OTHER_SECTIONS.items()}
    assert counts["beyond"] > 100 and counts["paper-quick"] > 8, counts
    shown = {(name, q.text) for name, b in OTHER_SECTIONS.items()
             for q in other_quotes(README, b)}
    assert shown >= set(OTHER_UNCHECKED), set(OTHER_UNCHECKED) - shown
    # every folder named exists and holds evidence
    for folders in BEYOND_BULLETS.values():
        for f in folders:
            assert folder_evidence(f), f


def test_every_other_quoted_estimate_is_its_folders_evidence() -> None:
    bad = other_unmatched(README)
    assert not bad, "\n".join(bad)


def test_the_paper_quick_table_is_the_committed_summary() -> None:
    start = README.index(PAPER_QUICK[0])
    section = README[start:README.index(PAPER_QUICK[1], start)]
    table = [line for line in section.splitlines() if line.startswith("|")]
    summary = (RESULTS / "paper-quick" / "summary-compact.md").read_text().splitlines()
    assert table == [line for line in summary if line.startswith("|")]


def alter(readme: str, old: str, new: str) -> str:
    """``readme`` with its one quote ``old`` (which may break across lines) made ``new``."""
    pattern = r"\s+".join(map(re.escape, old.split()))
    altered, n = re.subn(pattern, new, readme, count=1)
    assert n == 1 and altered != readme, old
    return altered


@pytest.mark.parametrize("old, new", [
    ("+0.37 [0.05, 0.75]", "+0.37 [0.05, 0.76]"),        # a widened interval (widened.txt)
    ("0.79 [0.70, 0.89]", "0.78 [0.70, 0.89]"),          # extra_stats.txt's early window
    ("+160 [50, 290]", "+160 [50, 300]"),               # td-error.md, 2 significant digits
    ("[−354.2, −2.1]", "[−354.2, −2.3]"),               # a bare interval
    ("+0.34 [0.08, 0.64]", "+0.34 [0.08, 0.65]"),        # extra_stats.md (DQN)
    ("+81 [12, 171]", "+81 [12, 181]"),                 # paper-quick
])
def test_an_altered_other_quote_is_caught(old: str, new: str) -> None:
    altered = alter(README, old, new)
    assert any(new in b for b in other_unmatched(altered)), new


def test_a_quote_of_another_folder_is_caught() -> None:
    # 0.95 [0.90, 0.99] is beyond-mountaincar-deep's fixed schedule; no Office World file holds it
    altered = alter(README, "+0.55 [0.20, 0.86]", "+0.95 [0.90, 0.99]")
    assert any("+0.95 [0.90, 0.99]" in b for b in other_unmatched(altered))
