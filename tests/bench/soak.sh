#!/bin/bash
# Soak run: one planner on 127.0.0.1 serving 1,000 concurrent searches for SECONDS, mixed
# policies and areas from 10 x 10 to 64 x 64 (each group a `radsearch bench` client), within
# the planner's default budgets, each detector dwelling DWELL seconds between measurements.
# Prints the planner's RSS every 30 s and each group's observations per second, Observe
# latency p50 / p99 and errors. A tool with figures, not a ctest test.
#   tests/bench/soak.sh [SECONDS=600] [BUILD_DIR=build] [DWELL=1]
set -eu
seconds=${1:-600}
build=${2:-build}
dwell=${3:-1}
dir=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$dir"
}
trap cleanup EXIT

# Open areas of 20, 32 and 64 a side, and 32 x 32 with rectangular obstacles.
python3 - "$dir" <<'EOF'
import random, sys
d = sys.argv[1]
def write(name, side, boxes=()):
    rows = [['.'] * side for _ in range(side)]
    for x0, y0, w, h in boxes:
        for y in range(y0, y0 + h):
            for x in range(x0, x0 + w):
                rows[y][x] = '#'
    rows[0][0] = '.'
    with open(f"{d}/{name}.txt", "w") as f:
        f.write("\n".join("".join(r) for r in reversed(rows)) + "\n")
for side in (20, 32, 64):
    write(f"open{side}", side)
rng = random.Random(5)
write("obstacles32", 32, [(rng.randrange(3, 27), rng.randrange(3, 27), rng.randrange(2, 6),
                           rng.randrange(2, 6)) for _ in range(6)])
EOF

port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
addr=127.0.0.1:$port
deploy/seed-store.sh models/pretrained "$dir/store" >/dev/null 2>&1
"$build/server/planner/radsearch-planner" --listen "$addr" --store "$dir/store" \
  >"$dir/planner.log" 2>&1 &
planner=$!
pids+=("$planner")
for _ in $(seq 50); do
  grep -q "planner listening" "$dir/planner.log" && break
  sleep 0.2
done

# sessions policy layout: 240 of them keep a posterior (dqn's shipped model reads the source
# plane), within the planner's --max-large-sessions (256).
groups="80 dqn empty
200 gradient trap2
160 uniform1 one-wall
40 bayes trap1-4m
150 gradient $dir/open20.txt
40 bayes $dir/open20.txt
130 gradient $dir/obstacles32.txt
40 bayes $dir/obstacles32.txt
120 gradient $dir/open64.txt
40 bayes $dir/open64.txt"
echo "soak: $(echo "$groups" | awk '{s += $1} END {print s}') sessions dwelling $dwell s, for" \
  "$seconds s, against the planner at $addr (pid $planner) on $(nproc) CPUs"
i=0
clients=()
while read -r n policy layout; do
  "$build/client/radsearch" bench --server "$addr" --sessions "$n" --seconds "$seconds" \
    --policy "$policy" --layout "$layout" --seed "$((i + 1))" --dwell "$dwell" --json \
    >"$dir/group$i.json" 2>"$dir/group$i.err" &
  clients+=($!)
  pids+=($!)
  i=$((i + 1))
done <<<"$groups"

start=$(date +%s)
rss() { awk '/VmRSS/ {printf "%.1f MiB", $2 / 1024}' "/proc/$planner/status"; }
hwm() { awk '/VmHWM/ {printf "%.1f MiB", $2 / 1024}' "/proc/$planner/status"; }
while kill -0 "${clients[0]}" 2>/dev/null; do
  echo "t=$(($(date +%s) - start)) s: planner RSS $(rss) (peak $(hwm))"
  sleep 30
done
for c in "${clients[@]}"; do wait "$c" || true; done
echo "end: planner RSS $(rss) (peak $(hwm))"

i=0
while read -r n policy layout; do
  python3 - "$dir/group$i.json" "$dir/group$i.err" "$n" "$policy" "$(basename "$layout" .txt)" <<'EOF'
import json, sys
path, err, n, policy, layout = sys.argv[1:]
try:
    r = json.load(open(path))
except Exception:
    print(f"{n:>4} {policy:<9} {layout:<12} failed: {open(err).read().strip()[:200]}")
    sys.exit()
lat = r["observe_latency_us"]
print(f"{n:>4} {policy:<9} {layout:<12} {r['observations_per_second']:8.0f} obs/s  "
      f"p50 {lat['p50'] / 1000:8.2f} ms  p99 {lat['p99'] / 1000:8.2f} ms  "
      f"{r['searches']:6d} searches  {r['errors']} errors {r.get('first_error', '')[:160]}")
EOF
  i=$((i + 1))
done <<<"$groups"
echo "planner log: $(grep -c . "$dir/planner.log") lines, $(grep -ci error "$dir/planner.log" || true) with 'error'"
