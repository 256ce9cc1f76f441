#!/usr/bin/env bash
# The long sweeps' routine on a fresh machine (a machine's files and processes do not survive a
# restart; the committed records are what resumes a sweep):
#   tools/paper-budget/run.sh pin [REV]                  a worktree /work/pb-run detached at REV (HEAD)
#   tools/paper-budget/run.sh sweep NAME DIR GLOB...     the runs of docs/results/DIR/sweep.yaml whose id
#                                                        matches a GLOB, from the pinned tree, one worker,
#                                                        out /work/sweeps/NAME, records straight into
#                                                        this checkout's docs/results/DIR/records
# Commit the records as they come; merge each finished session's manifest
# (tools/merge_sessions.py docs/results/DIR/manifest.json /work/sweeps/NAME/manifest.json).
# A JAX cell checkpoints itself into /work/sweeps/NAME/checkpoints every 10 minutes: on the same
# machine, the same command resumes it; on a new one it starts again.
# e.g. tools/paper-budget/run.sh sweep s1 paper-budget '*SafariCar-v0__cat-rl__*'
set -euo pipefail
main=$(cd "$(dirname "$0")/../.." && pwd)
case "${1:-}" in
  pin)
    git -C "$main" worktree add --detach /work/pb-run "${2:-HEAD}"
    ;;
  sweep)
    name=$2; dir=$3; shift 3
    only=()
    for g in "$@"; do only+=(--only "$g"); done
    cd /work/pb-run
    PYTHONPATH=$PWD/src exec nice -n 5 "$main/.venv/bin/symseed" experiment \
      "$main/docs/results/$dir/sweep.yaml" --out "/work/sweeps/$name" \
      --records "$main/docs/results/$dir/records" --workers 1 --no-progress "${only[@]}"
    ;;
  *)
    sed -n 2,13p "$0" >&2; exit 2
    ;;
esac
