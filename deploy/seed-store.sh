#!/usr/bin/env bash
# Usage: seed-store.sh SHIPPED_STORE STORE
#
# Makes STORE a working model store for a planner and a trainer, seeded from SHIPPED_STORE
# (the shipped models: models/pretrained, or share/radsearch/pretrained once installed). It
# creates STORE when it is missing and adds each shipped version that STORE lacks. A version
# number that STORE already uses for weights of its own (a fine-tune published there) is left
# alone, with a note. Each version is copied into a temporary folder beside its place and then
# renamed into it, so a planner scanning STORE never sees half a version, and two seeders at
# once (say a planner's and a trainer's container starting together) do not clash.
set -euo pipefail
case "${1:-}" in
  -h | --help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
esac
if [ $# -ne 2 ]; then
  echo "usage: seed-store.sh SHIPPED_STORE STORE (see --help)" >&2
  exit 2
fi
shipped=${1%/}
store=${2%/}
if [ ! -d "$shipped" ]; then
  echo "seed-store: no shipped store at $shipped" >&2
  exit 1
fi
mkdir -p "$store"
shopt -s nullglob
for version in "$shipped"/*/[0-9]*; do
  name=${version#"$shipped"/}
  copy="$store/$name"
  if [ -e "$copy" ]; then
    if ! cmp -s "$version/model.rsqn" "$copy/model.rsqn"; then
      echo "seed-store: note: $copy is not the shipped $name (a fine-tune?); remove $store" \
        "to start from the shipped store"
    fi
    continue
  fi
  mkdir -p "$(dirname "$copy")"
  tmp=$(mktemp -d "$(dirname "$copy")/.seed-XXXXXX")
  cp -r "$version/." "$tmp/"
  chmod u=rwx,go=rx "$tmp"
  if mv -T "$tmp" "$copy" 2>/dev/null; then
    echo "seed-store: added the shipped $name to $store"
  else
    rm -rf "$tmp"  # Another seeder put it there first.
  fi
done
