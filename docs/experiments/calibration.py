#!/usr/bin/env python3
"""How well the bayes posterior's path length predicts the search.

Reads the decision log that bayes-knobs.patch writes to stderr with LOGV=1 (one "R <policy>"
line per search, one "V <policy> <net/b> <S> <E[D]> <mass here>" line per decision) and prints,
for the first decisions and per band of expected net signal, the mean of the moves the search
still took minus the posterior-expected path length E[D], with a straight-line fit against the
spread S. See README.md beside this file.
"""
import sys


def searches(lines):
    current = {}  # Per policy instance (one per worker thread): its search's decisions.
    for line in lines:
        f = line.split()
        if not f or f[0] not in ("R", "V"):
            continue
        if f[0] == "R":
            if current.get(f[1]):
                yield current[f[1]]
            current[f[1]] = []
        else:
            current[f[1]].append(tuple(float(v) for v in f[2:6]))
    for decisions in current.values():
        if decisions:
            yield decisions


def fit(xs, ys):
    """Least-squares a + b x."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    b = sxy / sxx if sxx > 0 else 0.0
    return my - b * mx, b


def main(path):
    rows = []  # (decision index, net / b, S, E[D], moves still taken)
    count = 0
    with open(path) as f:
        for decisions in searches(f):
            count += 1
            n = len(decisions)
            for k, (net, spread, expected, _) in enumerate(decisions):
                rows.append((k, net, spread, expected, n - k))
    print("searches %d, decisions %d" % (count, len(rows)))
    for k in range(4):
        sel = [r for r in rows if r[0] == k]
        print("decision %d: E[D] %.2f, moves still taken %.2f, excess %.2f" % (
            k, sum(r[3] for r in sel) / len(sel), sum(r[4] for r in sel) / len(sel),
            sum(r[4] - r[3] for r in sel) / len(sel)))
    bands = [0, 0.3, 1, 3, 10, 30, float("inf")]
    for lo, hi in zip(bands, bands[1:]):
        sel = [r for r in rows if lo < r[1] <= hi]
        if len(sel) < 50:
            continue
        excess = [r[4] - r[3] for r in sel]
        a, b = fit([r[2] for r in sel], excess)
        print("net signal %4g-%-4g b: %6d decisions, mean S %.2f, excess %+.2f, fit %+.2f %+.3f S"
              % (lo, hi, len(sel), sum(r[2] for r in sel) / len(sel), sum(excess) / len(sel),
                 a, b))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "/dev/stdin")
