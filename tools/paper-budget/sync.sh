#!/usr/bin/env bash
# Part of the paper-budget routine (tools/paper-budget/): a worktree /work/pb-tree at main runs the
# sweep slices; /work/main is the checkout that commits their records.
# move pb-tree to main's HEAD: drop its untracked records that main holds byte-identical
cd /work/pb-tree
git status --short --porcelain docs/results/paper-budget/records | awk '$1=="??"{print $2}' | while read f; do
  if cmp -s "$f" "/work/main/$f"; then rm "$f"; else echo "kept (not in main or different): $f"; fi
done
git checkout -q --detach main && git log --oneline -1 | cut -c1-70
