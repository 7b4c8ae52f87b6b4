#!/bin/bash
# How long a planner takes to stop (SIGTERM) while a survey waits for its next line, with the
# gRPC client's default backup poll (5000 ms) and with radsearch's (100 ms). Prints figures;
# not run by ctest. Usage: tests/bench/planner_stop.sh [BUILD_DIR] [PORT]
set -eu
build=${1:-build}
addr=127.0.0.1:${2:-50999}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
deploy/seed-store.sh models/pretrained "$dir/store" >/dev/null 2>&1
for poll in 5000 100; do
  "$build/server/planner/radsearch-planner" --listen "$addr" --store "$dir/store" \
    >"$dir/planner.log" 2>&1 &
  planner=$!
  sleep 1
  rm -f "$dir/detector"
  mkfifo "$dir/detector"
  GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS=$poll "$build/client/radsearch" survey \
    --layout empty --policy bayes --server "$addr" <"$dir/detector" >"$dir/survey.out" 2>&1 &
  exec 3>"$dir/detector"
  echo 25 >&3  # The first line; the survey then waits for the second.
  sleep 1
  start=$(date +%s.%N)
  kill -TERM "$planner"
  wait "$planner" || true
  end=$(date +%s.%N)
  echo "backup poll ${poll} ms: the planner stopped $(echo "$end - $start" | bc) s after SIGTERM"
  exec 3>&-
  wait
done
