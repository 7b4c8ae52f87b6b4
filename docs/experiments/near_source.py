#!/usr/bin/env python3
"""How the bayes rule's decisions next to the source go.

Reads the log that bayes-knobs.patch writes to stderr with LOGW=1 (run with --threads 1):
one "W <path length> <wrong> <mass on the source's node> <largest node mass> <spread> <spread
weight> <net/b> <moves>" line per decision within two moves of the source's node, and after
each wrong one an "X" line with the detector's node and the four heaviest nodes. Prints, per
path length, the decisions, the wrong ones, the mean masses in the wrong ones, and how many of
the wrong ones have their two heaviest nodes opposite each other about the detector (mirror
images across a line through it). See README.md beside this file.
"""
import re
import sys

NODE = re.compile(r" (\d+),(\d+):([\d.]+)\(")


def main():
    lines = sys.stdin.read().split("\n")
    stats = {}
    for i, line in enumerate(lines):
        f = line.split()
        if not f or f[0] != "W":
            continue
        d = int(f[1])
        s = stats.setdefault(d, {"n": 0, "wrong": 0, "true": 0.0, "top": 0.0, "mirror": 0})
        s["n"] += 1
        if f[2] != "1":
            continue
        s["wrong"] += 1
        s["true"] += float(f[3])
        s["top"] += float(f[4])
        x = lines[i + 1] if i + 1 < len(lines) else ""
        at = re.search(r" at (\d+),(\d+) to ", x)
        nodes = NODE.findall(x.split("|")[1]) if at and "|" in x else []
        if len(nodes) >= 2:
            hx, hy = int(at.group(1)), int(at.group(2))
            (ax, ay, _), (bx, by, _) = nodes[:2]
            if int(ax) + int(bx) == 2 * hx and int(ay) + int(by) == 2 * hy:
                s["mirror"] += 1
    for d in sorted(stats):
        s = stats[d]
        w = max(1, s["wrong"])
        print(
            f"path length {d}: {s['n']} decisions, {s['wrong']} wrong "
            f"({100.0 * s['wrong'] / max(1, s['n']):.1f} %); in the wrong ones the source's node "
            f"holds {s['true'] / w:.3f} and the heaviest node {s['top'] / w:.3f} on average, "
            f"and {s['mirror']} have their two heaviest nodes opposite about the detector"
        )


if __name__ == "__main__":
    main()
