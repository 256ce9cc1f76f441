#!/usr/bin/env bash
# Part of the paper-budget routine (tools/paper-budget/): a worktree /work/pb-tree at main runs the
# sweep slices; /work/main is the checkout that commits their records.
# copy new records from the sweep tree into main (never overwriting)
cd /work/pb-tree && git status --short --porcelain docs/results/paper-budget/records | awk '$1=="??"{print $2}' | while read f; do cp -n "$f" "/work/main/$f"; done
ls /work/main/docs/results/paper-budget/records | wc -l
