"""Issue 17, hostile pass: ``symseed seeds --from part.json --json part.json`` (or ``--from`` a
link to the file ``--json`` names) replaced the partitioning it read by the seeds it wrote,
exit 0. It is refused in one line, exit 2, before anything is read; the file is unchanged."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from symseed.cli import main


@pytest.mark.parametrize("through_a_link", [False, True])
def test_the_from_file_is_not_the_output(tmp_path: Path, capsys: Any,
                                         through_a_link: bool) -> None:
    part = tmp_path / "part.json"
    part.write_text('{"schema": "symseed.partitioning/1"}\n')  # never read: refused first
    given = part
    if through_a_link:
        given = tmp_path / "link.json"
        given.symlink_to(part)
    assert main(["seeds", "--env", "CartPole-v1", "--from", str(given), "--json", str(part),
                 "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"symseed: error: --json {str(part)!r} is the --from file: the partitioning "
                   "would be replaced by the seeds; give another name"], err
    assert part.read_text() == '{"schema": "symseed.partitioning/1"}\n'
