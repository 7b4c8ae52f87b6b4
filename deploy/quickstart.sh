#!/usr/bin/env bash
# Installs what is missing, builds, starts the planner and the trainer on loopback with a
# copy of the shipped model store, waits until they are healthy, and runs a remote search
# on the one-wall area through the planner. Then keeps serving until Ctrl-C.
#
#   deploy/quickstart.sh          serve until Ctrl-C
#   deploy/quickstart.sh --once   stop after the demo search
#
# Ports: RADSEARCH_PLANNER_PORT (default 50051), RADSEARCH_TRAINER_PORT (default 50052).
set -euo pipefail
cd "$(dirname "$0")/.."
ONCE=0
for arg in "$@"; do
  case "$arg" in
    --once) ONCE=1 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "quickstart.sh: unknown argument '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

deploy/install-deps.sh
deploy/build.sh
BUILD_DIR=${RADSEARCH_BUILD_DIR:-build}
BIN_PLANNER="$BUILD_DIR/server/planner/radsearch-planner"
BIN_TRAINER="$BUILD_DIR/server/trainer/radsearch-trainer"
CLI="$BUILD_DIR/client/radsearch"
PLANNER_ADDR="127.0.0.1:${RADSEARCH_PLANNER_PORT:-50051}"
TRAINER_ADDR="127.0.0.1:${RADSEARCH_TRAINER_PORT:-50052}"

# A working copy of the shipped store: fine-tunes publish into it, the shipped one stays.
RUN_DIR=run/quickstart
mkdir -p "$RUN_DIR"
deploy/seed-store.sh models/pretrained "$RUN_DIR/store"

PIDS=()
stop() {
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
}
trap stop EXIT
trap 'exit 0' INT TERM

"$BIN_PLANNER" --listen "$PLANNER_ADDR" --store "$RUN_DIR/store" >"$RUN_DIR/planner.log" 2>&1 &
PIDS+=($!)
"$BIN_TRAINER" --listen "$TRAINER_ADDR" --store "$RUN_DIR/store" >"$RUN_DIR/trainer.log" 2>&1 &
PIDS+=($!)

wait_healthy() {
  for _ in $(seq 1 100); do
    if "$CLI" health --server "$1" >/dev/null 2>&1; then return 0; fi
    sleep 0.2
  done
  echo "quickstart.sh: $2 at $1 did not become healthy; see $RUN_DIR/$2.log" >&2
  tail -n 20 "$RUN_DIR/$2.log" >&2 || true
  exit 1
}
wait_healthy "$PLANNER_ADDR" planner
wait_healthy "$TRAINER_ADDR" trainer

echo
echo "== The planner ($PLANNER_ADDR) serves these models"
"$CLI" models list --server "$PLANNER_ADDR"
echo
echo "== A remote search on the one-wall area: the planner steers, a simulated detector"
echo "   measures (source behind the wall at (8.2, 2.4), 1000 cps)"
"$CLI" search --server "$PLANNER_ADDR" --layout one-wall --start 0,0 --source 8.2,2.4 \
  --intensity 1000 --delay 0

cat <<EOT

The planner listens on $PLANNER_ADDR and the trainer on $TRAINER_ADDR (logs in $RUN_DIR/).
Try, in another terminal:
  $CLI search --server $PLANNER_ADDR --layout trap2 --source 1.5,8.5 --intensity 1000 --policy bayes
  $CLI survey --server $PLANNER_ADDR --layout one-wall --policy bayes --log walk.log   (type the counts)
  $CLI estimate --layout one-wall walk.log   (that survey's estimate, afterwards, with no planner)
  $CLI bench --server $PLANNER_ADDR --sessions 64 --seconds 10
  $CLI finetune --server $TRAINER_ADDR --layout trap2 --wait
  $CLI jobs list --server $TRAINER_ADDR
  $CLI --help
EOT

if [ "$ONCE" = 1 ]; then exit 0; fi
echo
echo "Serving until Ctrl-C."
wait
