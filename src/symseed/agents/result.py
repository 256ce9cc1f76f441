"""The result of one training run: plain data, schema ``symseed.run/1``.

``RunResult.save(dir)`` writes ``run.json`` (this data) and ``config.yaml`` (the run's full
config, hyperparameters included) atomically; ``RunResult.load(dir)`` reads them back. Only
``summary.wall_seconds`` differs between two runs of the same config.
"""

from __future__ import annotations

import contextlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from symseed.agents.config import RunConfig, hyperparams_for
from symseed.core.documents import missing_keys, wrong_schema
from symseed.errors import UsageError
from symseed.io import (
    atomic_write,
    check_replaceable,
    check_writable_folder,
    load_yaml,
    parse_json,
    read_text,
)

SCHEMA = "symseed.run/1"
#: the files of a run folder
RUN_FILES = ("config.yaml", "run.json")
_SECTIONS = ("config", "versions", "seeds", "train", "eval", "visits", "summary")
_TRAIN_KEYS = ("episode_reward", "episode_length", "episode_success", "episode_start",
               "episode_end_step")
_SUMMARY_KEYS = ("episodes", "env_steps", "wall_seconds", "mean_train_reward",
                 "max_train_reward", "train_success_rate", "final_standard_mean_reward",
                 "final_standard_success", "final_paper10_mean_reward", "final_paper10_success")


@dataclass(frozen=True)
class RunResult:
    """One run's config, versions, seed-set summary, training records, evaluations, visits."""

    config: RunConfig
    versions: dict[str, str | None]
    seeds: dict[str, Any]
    train: dict[str, list[Any]]
    eval: list[dict[str, Any]]
    visits: dict[str, Any]
    summary: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA,
            "config": self.config.to_dict(),
            "versions": dict(self.versions),
            "seeds": dict(self.seeds),
            "train": {k: list(v) for k, v in self.train.items()},
            "eval": [dict(e) for e in self.eval],
            "visits": dict(self.visits),
            "summary": dict(self.summary),
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> RunResult:
        if (got := wrong_schema(data, SCHEMA)) is not None:
            raise UsageError(f"not a {SCHEMA} result ({got})")
        missing = missing_keys(data, _SECTIONS) or ", ".join(
            m for m in (missing_keys(data["train"], _TRAIN_KEYS),
                        missing_keys(data["summary"], _SUMMARY_KEYS)) if m)
        if missing:
            raise UsageError(f"{SCHEMA} result is missing {missing}")
        return cls(
            config=RunConfig.from_dict(data["config"]),
            versions=dict(data["versions"]),
            seeds=dict(data["seeds"]),
            train={k: list(v) for k, v in data["train"].items()},
            eval=[dict(e) for e in data["eval"]],
            visits=dict(data["visits"]),
            summary=dict(data["summary"]),
        )

    @staticmethod
    def check_destination(directory: str | os.PathLike[str], config: RunConfig) -> None:
        """UsageError unless :meth:`save` of a run of ``config`` into ``directory`` can write
        its files without losing another run: the folder is writable, its run files are
        regular files, and each of them already there is whole and of this very configuration
        (re-running it gives the same results). Checked before training."""
        d = Path(directory)
        check_writable_folder(d, "`out`", param="out")
        for name in RUN_FILES:
            check_replaceable(d / name, "`out`: run file", param="out")
        held_configs = [(d / name, _held_config(directory, d / name)) for name in RUN_FILES
                        if (d / name).is_file()]  # each read first: a damaged one is named
        for held, other in held_configs:
            if _effective(other) != _effective(config):
                raise UsageError(f"`out` {os.fspath(directory)!r} holds a different run "
                                 f"({str(held)!r}); give another `out`, or remove that folder "
                                 "to replace it", param="out")

    def save(self, directory: str | os.PathLike[str]) -> Path:
        """Write ``run.json`` and ``config.yaml`` into ``directory`` (created), atomically."""
        d = Path(directory)
        files = [(d / "config.yaml", self.config.to_yaml()),  # before the folder is made:
                 (d / "run.json", json.dumps(self.to_json(), allow_nan=False) + "\n")]  # no
        made = not d.exists()  # empty folder is left if they cannot be written
        d.mkdir(parents=True, exist_ok=True)
        new = [f for f, _ in files if not f.exists()]
        try:
            for f, text in files:
                atomic_write(f, text, what="`out`: run file", param="out")
        except BaseException:  # a full disk, an interrupt: no folder with half a run
            for f in new:
                with contextlib.suppress(OSError):
                    f.unlink()
            if made:
                with contextlib.suppress(OSError):
                    d.rmdir()
            raise
        return d

    @classmethod
    def load(cls, directory: str | os.PathLike[str]) -> RunResult:
        path = Path(directory) / "run.json"
        try:
            data = parse_json(read_text(path))
        except FileNotFoundError:
            raise UsageError(f"no run.json in {str(directory)!r}") from None
        except (OSError, ValueError) as e:  # not UTF-8, not JSON, nested too deeply
            raise UsageError(f"{str(path)!r} is not a readable JSON file: {e}") from None
        return cls.from_json(data)


def _held_config(directory: str | os.PathLike[str], held: Path) -> RunConfig:
    """The configuration a run file already in ``directory`` holds; UsageError naming the file
    when it is damaged (it is kept: a run that cannot be read is not known to be this one)."""
    try:
        text = read_text(held)
        data = parse_json(text) if held.suffix == ".json" else load_yaml(text)
        if held.suffix == ".json":
            data = data.get("config") if isinstance(data, dict) else None
        return RunConfig.from_dict(data)
    except (UsageError, TypeError, AttributeError, ValueError, OSError) as e:
        problem = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UsageError(f"`out` {os.fspath(directory)!r}: run file {str(held)!r} is damaged: "
                         f"{problem}; it is kept: repair it, or remove that folder to "
                         "replace it", param="out") from None


def _effective(config: RunConfig) -> RunConfig:
    return config.replace(hyperparams=hyperparams_for(config))
