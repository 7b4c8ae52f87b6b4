#!/usr/bin/env bash
# Long fuzz runs with libFuzzer: builds the fuzz targets of tests/fuzz with clang-14,
# AddressSanitizer and UndefinedBehaviorSanitizer into build-fuzz/, then runs each for
# SECONDS (default 300) on a copy of its committed corpus, and prints libFuzzer's figures.
#   deploy/fuzz.sh [SECONDS] [TARGET ...]     targets: layout model_file planner_request
#                                             survey_log job_journal (default: all)
# New inputs stay in build-fuzz/corpus/<target>; a crash's input in build-fuzz/crash-*.
# Installs what it needs besides deploy/install-deps.sh's: clang-14 and libfuzzer-14-dev.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
for p in clang-14 libfuzzer-14-dev; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    SUDO=; [ "$(id -u)" -eq 0 ] || SUDO=sudo
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "$p" >/dev/null
  fi
done
SECONDS_EACH=${1:-300}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(layout model_file planner_request survey_log job_journal)
BUILD=build-fuzz
CC=clang-14 CXX=clang++-14 cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DRADSEARCH_SANITIZE=ON -DRADSEARCH_LIBFUZZER=ON \
  -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link -DCMAKE_C_FLAGS=-fsanitize=fuzzer-no-link >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target "${TARGETS[@]/#/fuzz_}"
for t in "${TARGETS[@]}"; do
  mkdir -p "$BUILD/corpus/$t"
  cp -n tests/fuzz/corpus/"$t"/* "$BUILD/corpus/$t/" 2>/dev/null || true
  echo "== $t: ${SECONDS_EACH} s"
  (cd "$BUILD" && "./tests/fuzz/fuzz_$t" -max_total_time="$SECONDS_EACH" -max_len=65536 \
     -print_final_stats=1 "corpus/$t" 2>&1 | grep -E "^(#[0-9]+.*DONE|stat::|==[0-9]+==ERROR|SUMMARY)" || true)
done
