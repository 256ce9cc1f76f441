#!/usr/bin/env bash
# Part of the paper-budget routine (tools/paper-budget/): a worktree /work/pb-tree at main runs the
# sweep slices; /work/main is the checkout that commits their records.
# usage: queue.sh NAME GLOB...: one sweep process per glob, each into its own --out
# (pb-NAME/<n>: a sweep folder is tied to the preset it started with; the records in the
# sweep tree are what resumes). Never edit this file while a queue runs it.
name=$1; shift
cd /work/pb-tree; export PYTHONPATH=/work/pb-tree/src
n=0
for g in "$@"; do
  n=$((n + 1))
  echo "=== $(date -u +%FT%TZ) start $g"
  /work/main/.venv/bin/symseed experiment --preset paper-budget --out "/work/sweeps/pb-$name/$n" \
    --records docs/results/paper-budget/records --only "$g" --workers 1 --no-progress
  rc=$?
  echo "=== $(date -u +%FT%TZ) end $g rc=$rc"
done
