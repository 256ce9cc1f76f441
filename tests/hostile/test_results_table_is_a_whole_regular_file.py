"""Hostile: :func:`symseed.experiments.read_table` took a folder named ``results.parquet`` as
a Parquet dataset and returned the rows of the files inside it, said "no such file" of a FIFO
(which exists), and returned a table whose never-empty columns (``sweep``, ``run_id``,
``metric``, ``value``, ...) held nulls. Each is now refused in one line naming the file and
the problem."""

from __future__ import annotations

import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from symseed.errors import UsageError
from symseed.experiments import read_table

GOOD = Path(__file__).parents[2] / "docs" / "results" / "beyond-deep" / "results.parquet"


@pytest.fixture(scope="module")
def table() -> pa.Table:
    return read_table(GOOD)


def test_a_folder_is_not_a_table(tmp_path: Path, table: pa.Table) -> None:
    folder = tmp_path / "results.parquet"
    folder.mkdir()
    pq.write_table(table, folder / "part-0.parquet")
    with pytest.raises(UsageError) as e:
        read_table(folder)
    assert str(e.value) == f"results table {str(folder)!r}: a directory, not a Parquet file"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_is_not_a_table(tmp_path: Path) -> None:
    fifo = tmp_path / "results.parquet"
    os.mkfifo(fifo)
    with pytest.raises(UsageError) as e:
        read_table(fifo)
    assert str(e.value) == (f"results table {str(fifo)!r}: not a regular file, not a "
                            "Parquet file")


def test_nulls_in_a_column_never_empty_are_refused(tmp_path: Path, table: pa.Table) -> None:
    i = table.schema.get_field_index("metric")
    field = table.schema.field(i)
    damaged = table.set_column(i, field.with_nullable(True),
                               pa.nulls(table.num_rows, field.type))
    path = tmp_path / "results.parquet"
    pq.write_table(damaged, path)
    with pytest.raises(UsageError) as e:
        read_table(path)
    assert str(e.value) == (f"results table {str(path)!r}: column 'metric' has "
                            f"{table.num_rows} empty values; it has one in every row")


def test_the_committed_table_still_reads(table: pa.Table) -> None:
    assert table.num_rows > 0
