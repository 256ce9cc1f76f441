"""Running the suite in parallel (``-n auto --dist load`` in pyproject.toml's addopts).

The suite's time is dominated by a few long tests (the JAX learners' compiles, the properties of
tests/engine/test_properties.py, the sweeps' subprocesses). Two things keep them off the
critical path without weakening them:

- the long tests are collected first, longest first (:data:`LONG`, their measured seconds),
  so that each starts at once on its own worker;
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
import signal
from typing import Any

import pytest

# A suite started in the background of a non-interactive shell (`cmd &`, nohup) inherits SIGINT
# ignored, and so would every command a test runs: the Ctrl-C tests would then test nothing.
# A Python handler here is reset to the default in each process a test starts (exec resets
# handled signals, not ignored ones), as it is under a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

# JAX (the JAX ports and learners) on one thread per test worker: XLA's CPU thread pools
# otherwise take both cores from inside one worker and slow the other worker's tests ~10x.
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false "
                      "intra_op_parallelism_threads=1")

#: nodeid (or nodeid prefix) -> seconds, measured with ``pytest -n 2 --durations=40`` on the
#: 2-core machine while other work kept it loaded (about 4 runnable processes per core: the
#: times are ~3-4x those of an idle machine); only the order matters
LONG: dict[str, float] = {
    "tests/agents/test_jax_learners.py::test_batch_equals_each_run_alone": 141,
    # its module's fixture (one CartPole PPO run) is set up by the first test that uses it
    "tests/agents/test_jax_learners.py::test_run_result_has_both_protocols_at_the_schedule": 82,
    "tests/engine/test_properties.py::test_random_programs_decimal_constants_quick": 79,
    "tests/engine/test_properties.py::test_random_programs_exact_constants_quick": 65,
    "tests/engine/test_properties.py::test_same_json_in_fresh_processes": 61,
    "tests/experiments/test_sweep.py::test_ray_backend_gives_the_same_table": 45,
    "tests/experiments/test_sweep.py::test_killed_sweep_resumes_from_the_command_line": 35,
    "tests/cli/test_readme.py::test_readme_python_block": 31,
    "tests/agents/test_jax_learners.py::test_learns_the_chain": 30,
    "tests/agents/test_jax_learners.py::test_ppo_batch_size_above_the_rollout_is_one_minibatch_of_the_rollout": 60,
    # its module's fixture (Safari Car's backward seeds) is set up by the first test that uses it
    "tests/seeding/test_backward_seeds.py::test_safari_plans_replay_on_the_real_environment": 21,
    "tests/envs/test_jax_ports.py::test_float64_steps_equal_the_python_steps_bit_for_bit": 27,
    "tests/experiments/test_sweep.py::test_interrupted_sweep_resumes_each_run_exactly_once": 25,
    "tests/engine/test_completeness.py::test_uniform_samples_take_known_paths": 19,
    "tests/envs/test_partition_envs.py::test_random_states_take_no_path_outside_the_partitions": 19,
    "tests/experiments/test_sweep.py::test_a_failing_run_is_reported_and_retried_the_others_finish": 18,
    "tests/engine/test_properties.py::test_random_programs_smtlib_parses": 17,
    "tests/engine/test_properties.py::test_random_programs_deterministic": 16,
    "tests/reach/test_envs.py::test_taxi_two_actions": 16,
    "tests/seeding/test_sampling.py::test_every_seed_in_bounds_and_replays_to_its_partition": 14,
    "tests/experiments/test_report.py::test_an_independent_script_recomputes_the_comparisons": 14,
    "tests/seeding/test_sampling.py::test_integer_lattice_seeds_replay": 13,
    "tests/reach/test_envs.py::test_env_partitions_completely_as_it_is[CliffWalkingSlippery-v1]": 12,
    "tests/envs/test_jax_ports.py::test_p_seed_1_draws_partitions_then_seeds_uniformly": 12,
    "tests/engine/test_interval_reach.py::test_large_transcendental_conditions_are_refuted_or_reached_by_intervals": 10,
    "tests/engine/test_completeness.py::test_samples_run_the_same_lines_symbolically_and_plainly": 10,
    "tests/test_typing.py": 5,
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
