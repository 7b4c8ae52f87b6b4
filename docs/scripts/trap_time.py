#!/usr/bin/env python3
"""Relative trapped time on trap2 (paper Figure 11): share of moves in the lower 60 % of
the area (y <= 5), over 20 seeded searches with the source at (0.2, 8.8), 1000 cps.

    docs/scripts/trap_time.py oracle bayes dqn gradient     (from the repository root)
"""
import json
import subprocess
import sys

LAB = "build/models/tools/radsearch-lab"


def trapped(policy, layout="trap2", ymax=5, runs=20, source="0.2,8.8", intensity=1000):
    shares, found, steps = [], 0, []
    for seed in range(1, runs + 1):
        out = subprocess.run([LAB, "simulate", "--layout", layout, "--source", source,
                              "--intensity", str(intensity), "--policy", policy,
                              "--seed", str(seed), "--json"],
                             capture_output=True, text=True, check=True).stdout
        j = json.loads(out)
        moves = j["path"][1:]
        shares.append(sum(1 for p in moves if p["y"] <= ymax) / max(1, len(moves)))
        found += j["found"]
        steps.append(j["steps"])
    return sum(shares) / len(shares), found, sum(steps) / len(steps)


for name in sys.argv[1:]:
    t, f, s = trapped(name)
    print(f"trap2 {name}: relative trapped time {t:.3f}, found {f}/20, mean steps {s:.1f}")
