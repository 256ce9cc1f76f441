"""Running the suite in parallel (``-n auto --dist load`` in pyproject.toml's addopts).

The suite's time is dominated by a few long Hypothesis properties (tests/engine/
test_properties.py, up to 1.5 minutes each on one core). Two things keep them off the critical
path without weakening them:

- the long tests are collected first, longest first (:data:`LONG`, seconds measured on one
  core), so that each starts at once on its own worker;
- with ``--dist load`` each worker holds two tests, the one it runs and the next (xdist's own
  load scheduler sends consecutive batches, which would line up two long tests on the same
  worker); a worker is first given one test from the front and one from the back of that order,
  then the next from the front whenever it finishes one: longest-processing-time-first
  scheduling, one test ahead.

``-n 0`` runs everything in one process, in the same order. The table only orders tests; a test
missing from it runs in its collection order after the long ones.
"""

from __future__ import annotations

import os
from typing import Any

import pytest

# JAX (the JAX ports and learners) on one thread per test worker: XLA's CPU thread pools
# otherwise take both cores from inside one worker and slow the other worker's tests ~10x.
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false "
                      "intra_op_parallelism_threads=1")

#: nodeid (or nodeid prefix) -> seconds on one core of the 2-core machine, measured with
#: ``pytest -n 0 --durations=40`` (rounded); only the order matters
LONG: dict[str, float] = {
    "tests/engine/test_properties.py::test_random_programs_smtlib_parses": 86,
    "tests/engine/test_properties.py::test_random_programs_decimal_constants": 42,
    "tests/engine/test_properties.py::test_random_programs_exact_constants": 38,
    "tests/test_typing.py": 25,
    "tests/engine/test_properties.py::test_same_json_in_fresh_processes": 18,
    "tests/engine/test_properties.py::test_random_programs_deterministic": 17,
    "tests/agents/test_jax_learners.py::test_batch_equals_each_run_alone": 37,
    "tests/agents/test_jax_learners.py::test_run_result_has_both_protocols_at_the_schedule": 18,
    "tests/agents/test_jax_learners.py::test_learns_the_chain": 17,
    "tests/envs/test_partition_envs.py::test_random_states_take_no_path_outside_the_partitions": 12,
    "tests/experiments/test_sweep.py::test_killed_sweep_resumes_from_the_command_line": 15,
    "tests/experiments/test_sweep.py::test_ray_backend_gives_the_same_table": 15,
    "tests/envs/test_jax_ports.py::test_float64_steps_equal_the_python_steps_bit_for_bit": 8,
    "tests/cli/test_readme.py::test_readme_environment_table": 8,
    "tests/engine/test_completeness.py::test_uniform_samples_take_known_paths": 3,
    "tests/cli/test_signals.py": 2.5,
    "tests/reach/test_envs.py::test_taxi_two_actions": 4,
    "tests/reach/test_envs.py::test_env_partitions_completely_as_it_is[CliffWalkingSlippery-v1]": 4,
    "tests/reach/test_envs.py::test_env_partitions_completely_as_it_is[symseed/OfficeWorld1-v0]": 3,
    "tests/cli/test_readme.py::test_readme_shell_line": 2.5,
    "tests/engine/test_properties.py::test_safari_same_json_in_fresh_processes": 2.5,
}


def _expected_seconds(item: pytest.Item) -> float:
    nodeid = item.nodeid
    best = 0.0
    for key, seconds in LONG.items():
        if nodeid == key or nodeid.startswith(key + "[") or nodeid.startswith(key + "::") \
                or (key.endswith(".py") and nodeid.startswith(key)):
            best = max(best, seconds)
    return best


def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config,
                                  items: list[pytest.Item]) -> None:
    items.sort(key=lambda it: -_expected_seconds(it))  # stable: the rest keeps its order


def pytest_xdist_make_scheduler(config: pytest.Config, log: Any) -> Any:
    if config.getvalue("dist") != "load":
        return None
    from xdist.scheduler import LoadScheduling

    if not all(hasattr(LoadScheduling, a) for a in ("_send_tests", "_check_nodes_have_same_collection")):
        return None  # another xdist than the one this was written against: its own scheduler

    class LongestFirst(LoadScheduling):
        """xdist's load scheduling, two tests per worker (a worker runs a test only once it
        knows the next one), the next from the front of the longest-first order: each worker
        starts with one test from the front and one from the back, so no worker gets two long
        tests queued behind each other."""

        def schedule(self) -> None:
            assert self.collection_is_completed
            if self.collection is None:
                if not self._check_nodes_have_same_collection():
                    self.log("**Different tests collected, aborting run**")
                    return
                self.collection = next(iter(self.node2collection.values()))
                self.pending[:] = range(len(self.collection))
                for node in self.nodes:
                    first = self.pending[:1] + self.pending[-1:] if len(self.pending) > 1 else self.pending[:]
                    for i in first:
                        self.pending.remove(i)
                    if first:
                        self.node2pending[node].extend(first)
                        node.send_runtest_some(first)
            for node in self.nodes:
                self.check_schedule(node)

        def check_schedule(self, node: Any, duration: float = 0) -> None:
            if node.shutting_down:
                return
            if self.pending:
                missing = 2 - len(self.node2pending[node])
                if missing > 0:
                    self._send_tests(node, missing)
            else:
                node.shutdown()

    return LongestFirst(config, log)
