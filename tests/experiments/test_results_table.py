"""The results table: text columns kept dictionary-encoded, and a reader that validates."""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from symseed.errors import UsageError
from symseed.experiments.results import SCHEMA, SCHEMA_TAG, TEXT, read_table


def test_the_written_table_keeps_each_config_once_per_run(uninterrupted: Path) -> None:
    t = read_table(uninterrupted / "results.parquet")
    assert t.schema.field("config").type == TEXT
    runs = set(t["run_id"].to_pylist())
    configs = [c for chunk in t["config"].chunks for c in chunk.dictionary.to_pylist()]
    assert len(t) > 10 * len(runs)  # many rows per run ...
    assert len(configs) <= len(runs) * t["config"].num_chunks  # ... one config string each


def test_every_text_column_shares_one_dictionary_over_the_runs() -> None:
    """A dictionary per run made Parquet fall back to plain values at each change: the
    paper-budget table grew from 12 MB to 170 MB."""
    from symseed.experiments import SweepConfig, expand
    from symseed.experiments.results import build_table

    from sweep_tasks import tiny_sweep

    specs = expand(SweepConfig.from_dict(tiny_sweep()))[:3]
    fake = {"eval": [{"protocol": "standard", "episode": 10 * i, "step": 100 * i,
                      "mean_reward": float(i), "success_rate": 0.5, "n": 1} for i in range(4)],
            "summary": {"episodes": 40}}
    t = build_table("s", [(s, {**fake, "config": dict(s.config)}) for s in specs])
    assert len(set(t["run_id"].to_pylist())) == 3
    for f in SCHEMA:
        if f.type == TEXT:
            chunks = t[f.name].chunks
            assert all(c.dictionary.equals(chunks[0].dictionary) for c in chunks), f.name
    assert len(t["config"].chunks[0].dictionary) == 3


def _write(path: Path, table: pa.Table) -> Path:
    pq.write_table(table, path)
    return path


def _tagged(table: pa.Table, tag: str = SCHEMA_TAG) -> pa.Table:
    return table.replace_schema_metadata({"symseed.schema": tag})


def test_a_table_with_plain_text_columns_is_read(tmp_path: Path) -> None:
    plain = pa.schema([pa.field(f.name, pa.string() if f.type == TEXT else f.type)
                       for f in SCHEMA])
    t = read_table(_write(tmp_path / "r.parquet", _tagged(plain.empty_table())))
    assert t.schema.names == SCHEMA.names


@pytest.mark.parametrize(("make", "problem"), [
    (lambda p: p.write_bytes(b"not parquet at all"), "not a readable Parquet file"),
    (lambda p: _write(p, SCHEMA.empty_table()), "not a symseed.results/1 table (schema tag None)"),
    (lambda p: _write(p, _tagged(SCHEMA.empty_table(), "symseed.results/0")),
     "not a symseed.results/1 table (schema tag 'symseed.results/0')"),
    (lambda p: _write(p, _tagged(SCHEMA.empty_table().drop_columns(["value"]))),
     "are not the symseed.results/1 columns"),
    (lambda p: _write(p, _tagged(SCHEMA.empty_table().set_column(
        SCHEMA.get_field_index("value"), "value", pa.array([], pa.string())))),
     "column 'value' is string, not double"),
])
def test_a_damaged_or_foreign_table_is_refused_naming_the_file(tmp_path: Path, make: object,
                                                               problem: str) -> None:
    path = tmp_path / "results.parquet"
    make(path)  # type: ignore[operator]
    with pytest.raises(UsageError) as e:
        read_table(path)
    assert str(e.value).startswith(f"results table {str(path)!r}: ")
    assert problem in str(e.value)


def test_a_missing_table_is_named(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="results.parquet'.*: no such file"):
        read_table(tmp_path / "results.parquet")
