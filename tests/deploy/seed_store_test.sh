#!/usr/bin/env bash
# deploy/seed-store.sh: seeds a working store from the shipped one, idempotently, leaves a
# fine-tune alone, and two seeders at once leave one complete store.
# Usage: seed_store_test.sh SOURCE_DIR
set -euo pipefail
src=$1
seed="$src/deploy/seed-store.sh"
shipped="$src/models/pretrained"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# The versions the shipped store holds, as "name/version".
mapfile -t versions < <(cd "$shipped" && ls -d -- */[0-9]* | sort)
[ ${#versions[@]} -ge 1 ] || fail "no shipped versions in $shipped"

same_as_shipped() {  # STORE: every shipped version there, byte for byte, and nothing else.
  for v in "${versions[@]}"; do
    diff -r "$shipped/$v" "$1/$v" >/dev/null || fail "$1/$v differs from the shipped $v"
  done
  [ -z "$(find "$1" -name '.seed-*')" ] || fail "temporary folders left in $1"
}

# A fresh store: every version added, and said so.
out=$("$seed" "$shipped" "$tmp/store")
same_as_shipped "$tmp/store"
[ "$(grep -c 'added the shipped' <<<"$out")" -eq ${#versions[@]} ] || fail "unexpected output: $out"

# Again: nothing to do, nothing said.
out=$("$seed" "$shipped" "$tmp/store")
[ -z "$out" ] || fail "a second seeding said: $out"

# A version the store holds with weights of its own is left alone, with a note; a missing one
# comes back.
last=${versions[${#versions[@]}-1]}
echo "fine-tuned" >"$tmp/store/$last/model.rsqn"
rm -rf "$tmp/store/${versions[0]}"
out=$("$seed" "$shipped" "$tmp/store")
grep -q "note: $tmp/store/$last is not the shipped $last" <<<"$out" || fail "no note: $out"
[ "$(cat "$tmp/store/$last/model.rsqn")" = "fine-tuned" ] || fail "the fine-tune was overwritten"
if [ ${#versions[@]} -gt 1 ]; then
  diff -r "$shipped/${versions[0]}" "$tmp/store/${versions[0]}" >/dev/null ||
    fail "the missing ${versions[0]} was not added again"
fi

# Eight seeders at once on a fresh store: all succeed, each version added once.
pids=()
for i in 1 2 3 4 5 6 7 8; do
  "$seed" "$shipped" "$tmp/race" >"$tmp/race-$i.log" 2>&1 &
  pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid" || fail "a concurrent seeder failed: $(cat "$tmp"/race-*.log)"; done
same_as_shipped "$tmp/race"
[ "$(cat "$tmp"/race-*.log | grep -c 'added the shipped')" -eq ${#versions[@]} ] ||
  fail "versions added more or less than once: $(cat "$tmp"/race-*.log)"

# Errors: a missing shipped store (1), wrong arguments (2).
set +e
"$seed" "$tmp/nowhere" "$tmp/x" 2>"$tmp/err"
rc=$?
set -e
[ $rc -eq 1 ] && grep -q "no shipped store at $tmp/nowhere" "$tmp/err" || fail "missing store: rc $rc"
set +e
"$seed" only-one 2>"$tmp/err"
rc=$?
set -e
[ $rc -eq 2 ] && grep -q usage "$tmp/err" || fail "one argument: rc $rc"
"$seed" --help | grep -q "Usage: seed-store.sh SHIPPED_STORE STORE" || fail "--help"
echo "seed-store: all checks passed"
