#!/usr/bin/env bash
# The paper's estimation test (Table 1): no wall, 500 cps, 9 source positions on a 3 x 3
# spread (x, y in {1.7, 4.6, 7.5}), 20 searches each, ML estimate after every search.
# Prints per navigator the errors averaged over the 9 positions.   (from the repository root)
set -euo pipefail
LAB=build/models/tools/radsearch-lab
policies=("$@")
[ ${#policies[@]} -gt 0 ] || policies=(uniform1 uniform2 uniform3 gradient)
for p in "${policies[@]}"; do
  for x in 1.7 4.6 7.5; do for y in 1.7 4.6 7.5; do
    "$LAB" evaluate --layout empty --intensity 500 --source "$x,$y" --episodes 20 --policy "$p" --estimate --seed 1 --json
  done; done | python3 -c "
import sys, json
rows = [json.loads(l) for l in sys.stdin]
e = lambda k: sum(r['estimate_error'][k] for r in rows) / len(rows)
print('$p: x %.3f m, y %.3f m, intensity %.1f %%, mean moves %.2f' % (e('x'), e('y'), 100 * e('intensity'), sum(r['mean_steps'] for r in rows) / len(rows)))"
done
