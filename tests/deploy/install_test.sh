#!/usr/bin/env bash
# The install rules: `cmake --install` of a built tree into a scratch prefix puts the binaries,
# the shipped store, layouts, .proto files, systemd units and the store seeder in their places,
# and the installed binaries read the installed store and layouts, not the source tree's.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
planner_pid=
cleanup() {
  [ -n "$planner_pid" ] && kill -TERM "$planner_pid" 2>/dev/null && wait "$planner_pid" || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

prefix="$tmp/prefix"
cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" || fail "cmake --install: $(cat "$tmp/install.log")"
share="$prefix/share/radsearch"
for f in bin/radsearch bin/radsearch-planner bin/radsearch-trainer bin/radsearch-lab \
  bin/radsearch-train bin/radsearch-seed-store share/radsearch/proto/radsearch/v1/radsearch.proto \
  share/radsearch/systemd/radsearch-planner.service share/radsearch/systemd/radsearch-trainer.service \
  share/radsearch/layouts/one-wall.txt; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
diff -r "$src/models/pretrained" "$share/pretrained" >/dev/null || fail "the installed store differs"
[ -z "$(find "$share/layouts" -type f ! -name '*.txt')" ] || fail "non-layout files installed"

# The installed CLI and lab name the installed layouts when a layout is unknown.
for tool in radsearch radsearch-lab; do
  if [ $tool = radsearch ]; then args=(search --layout no-such-area --source 1,1); else
    args=(simulate --layout no-such-area --source 1,1); fi
  set +e
  "$prefix/bin/$tool" "${args[@]}" >"$tmp/out" 2>&1
  set -e
  grep -q "shipped layouts, in $share/layouts: .*one-wall" "$tmp/out" ||
    fail "$tool does not read the installed layouts: $(cat "$tmp/out")"
done
# The installed lab runs a search on a shipped layout by name.
"$prefix/bin/radsearch-lab" simulate --layout one-wall --source 8.2,2.4 --intensity 1000 \
  >"$tmp/out" 2>&1 || fail "radsearch-lab simulate --layout one-wall: $(cat "$tmp/out")"

# The installed planner serves the installed store by default.
"$prefix/bin/radsearch-planner" --listen 127.0.0.1:0 >"$tmp/planner.log" 2>&1 &
planner_pid=$!
for _ in $(seq 1 100); do
  grep -q "listening" "$tmp/planner.log" && break
  sleep 0.1
done
grep -q "planner listening on port [0-9]*, plaintext, auth [^(]*(radsearch [0-9.]*, model store $share/pretrained, [1-9]" \
  "$tmp/planner.log" || fail "the planner does not serve the installed store: $(cat "$tmp/planner.log")"

# The installed seeder makes a working store from the installed one.
"$prefix/bin/radsearch-seed-store" "$share/pretrained" "$tmp/store" >/dev/null
diff -r "$share/pretrained" "$tmp/store" >/dev/null || fail "radsearch-seed-store"
# The installed systemd units, with their /usr/local paths pointed at the scratch prefix, pass
# systemd's own check: known keys, and every command they run installed and executable.
if command -v systemd-analyze >/dev/null; then
  for unit in radsearch-planner.service radsearch-trainer.service; do
    sed "s|/usr/local|$prefix|g" "$share/systemd/$unit" >"$tmp/$unit"
    out=$(systemd-analyze verify "$tmp/$unit" 2>&1) && [ -z "$out" ] || fail "$unit: $out"
  done
else
  echo "install: no systemd-analyze here; the units were not verified"
fi
echo "install: all checks passed"
