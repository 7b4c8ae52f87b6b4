#!/usr/bin/env bash
# docs/experiments: every experiment patch still applies to the tree, as its README tells a
# reader to apply it (to a copy of the tree, with git apply).
# Usage: experiment_patches_test.sh SOURCE_DIR
set -euo pipefail
src=$1
command -v git >/dev/null || { echo "SKIP: git is not installed"; exit 77; }
patches=("$src"/docs/experiments/*.patch)
[ -e "${patches[0]}" ] || { echo "FAIL: no patches in $src/docs/experiments" >&2; exit 1; }
failed=0
for p in "${patches[@]}"; do
  # --check applies nothing; outside a git checkout git apply works on the files alone.
  if (cd "$src" && git apply --check "$p"); then
    echo "applies: ${p#"$src"/}"
  else
    echo "FAIL: ${p#"$src"/} no longer applies to the tree; rebase it" >&2
    failed=1
  fi
done
exit $failed
