#!/usr/bin/env bash
# Builds the image and runs it the way "Containers" in docs/operations.md describes: a planner and a
# trainer on one volume, a remote search through the planner from the image's own CLI, a
# short fine-tune that the planner then serves, and clean stops. With podman it then plays
# deploy/kubernetes/radsearch.yaml (`podman kube play`) and runs a search in that pod. Needs
# docker or podman; uses only 127.0.0.1.
#
#   deploy/container/smoke-test.sh             build the image radsearch:smoke, then test it
#   deploy/container/smoke-test.sh IMAGE       test an image already built
#
# ENGINE=podman (or docker) picks the tool; ENGINE_RUN_ARGS adds arguments to each `run`.
set -euo pipefail
cd "$(dirname "$0")/../.."
ENGINE=${ENGINE:-$(command -v docker >/dev/null && docker info >/dev/null 2>&1 && echo docker || echo podman)}
read -r -a run_args <<<"${ENGINE_RUN_ARGS:-}"
image=${1:-}
if [ -z "$image" ]; then
  image=radsearch:smoke
  "$ENGINE" build -f deploy/container/Dockerfile -t "$image" .
fi
tag=radsearch-smoke-$$
volume=$tag
planner_port=${PLANNER_PORT:-50061}
trainer_port=${TRAINER_PORT:-50062}
cleanup() {
  "$ENGINE" rm -f "$tag-planner" "$tag-trainer" >/dev/null 2>&1 || true
  "$ENGINE" volume rm -f "$volume" >/dev/null 2>&1 || true
}
trap cleanup EXIT
fail() { echo "smoke-test: FAIL: $*" >&2; exit 1; }
cli() { "$ENGINE" run --rm "${run_args[@]}" --network host "$image" radsearch "$@"; }

"$ENGINE" volume create "$volume" >/dev/null
"$ENGINE" run -d "${run_args[@]}" --name "$tag-planner" -p "127.0.0.1:$planner_port:50051" \
  -v "$volume:/var/lib/radsearch" "$image" >/dev/null
"$ENGINE" run -d "${run_args[@]}" --name "$tag-trainer" -p "127.0.0.1:$trainer_port:50052" \
  -v "$volume:/var/lib/radsearch" "$image" \
  radsearch-trainer --listen 0.0.0.0:50052 --store /var/lib/radsearch/store >/dev/null

for _ in $(seq 1 100); do
  cli health --server "127.0.0.1:$planner_port" >/dev/null 2>&1 &&
    cli health --server "127.0.0.1:$trainer_port" >/dev/null 2>&1 && break
  sleep 0.3
done
cli health --server "127.0.0.1:$planner_port" || fail "the planner is not healthy"
cli health --server "127.0.0.1:$trainer_port" || fail "the trainer is not healthy"

echo "== a remote search through the containerised planner"
out=$(cli search --server "127.0.0.1:$planner_port" --layout one-wall --source 8.2,2.4 \
  --intensity 1000 --delay 0 --json)
grep -q '"source_reached": *true' <<<"$out" || fail "the search did not reach the source: $out"

echo "== a 200-episode fine-tune on trap2, published into the shared volume"
count_versions() { cli models list --server "127.0.0.1:$planner_port" | tail -n +2 | wc -l; }
versions_before=$(count_versions)
cli finetune --server "127.0.0.1:$trainer_port" --layout trap2 --episodes 200 --wait >/dev/null
for _ in $(seq 1 50); do
  versions=$(count_versions)
  [ "$versions" -gt "$versions_before" ] && break
  sleep 0.2
done
[ "$versions" -eq $((versions_before + 1)) ] || fail "the planner did not pick up the fine-tune"
echo "   the planner now serves $versions versions (was $versions_before)"

echo "== clean stops on SIGTERM"
for c in planner trainer; do
  "$ENGINE" stop -t 20 "$tag-$c" >/dev/null
  code=$("$ENGINE" inspect -f '{{.State.ExitCode}}' "$tag-$c")
  [ "$code" = 0 ] || fail "the $c exited with $code: $("$ENGINE" logs "$tag-$c" 2>&1 | tail -5)"
  "$ENGINE" logs "$tag-$c" 2>&1 | grep -q "SIGTERM received" || fail "the $c logged no SIGTERM"
done
if [ "$(basename "$ENGINE")" = podman ]; then
  echo "== deploy/kubernetes/radsearch.yaml through podman kube play"
  manifest="$(mktemp -d)/radsearch.yaml"
  # Its own names, so that a radsearch deployed the same way here is left alone.
  sed -e "s|image: radsearch:latest|image: $image|" -e "s|radsearch-store|$tag-store|g" \
    -e "s|^  name: radsearch\$|  name: $tag|" deploy/kubernetes/radsearch.yaml >"$manifest"
  podman kube play "$manifest" >/dev/null
  pod_cli() { podman run --rm "${run_args[@]}" --pod "$tag-pod-0" "$image" radsearch "$@"; }
  ok=0
  for _ in $(seq 1 100); do
    pod_cli health --server 127.0.0.1:50051 >/dev/null 2>&1 &&
      pod_cli health --server 127.0.0.1:50052 >/dev/null 2>&1 && ok=1 && break
    sleep 0.3
  done
  out=$(pod_cli search --server 127.0.0.1:50051 --layout trap2 --source 1.5,8.5 --intensity 1000 \
    --policy bayes --delay 0 --json 2>&1 || true)
  podman kube down "$manifest" >/dev/null
  podman volume rm -f "$tag-store" >/dev/null
  [ $ok = 1 ] || fail "the pod's servers did not become healthy"
  grep -q '"source_reached": *true' <<<"$out" || fail "the search in the pod: $out"
fi
echo "smoke-test: all checks passed ($image)"
