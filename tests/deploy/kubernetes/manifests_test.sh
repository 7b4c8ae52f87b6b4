#!/usr/bin/env bash
# deploy/kubernetes checked offline: each manifest against the Kubernetes API schemas and its
# own cross-references (validate_manifests.js), the fleet's promises, the proxy configuration
# it embeds through haproxy's own check, and broken copies refused.
# Usage: manifests_test.sh <source dir>
set -euo pipefail
src=$1
here="$src/tests/deploy/kubernetes"
if [ ! -d "$here/node_modules/kubernetes-models" ]; then
  echo "kubernetes-models is not installed: run deploy/install-deps.sh" >&2
  exit 1
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
check() { node "$here/validate_manifests.js" "$@"; }

check "$src/deploy/kubernetes/radsearch.yaml"
check --fleet "$src/deploy/kubernetes/fleet.yaml"

# The proxy configuration in the fleet's ConfigMap is one haproxy accepts.
sed -n '/haproxy.cfg: |/,/^---/p' "$src/deploy/kubernetes/fleet.yaml" | sed '1d;$d' |
  sed 's/^    //' >"$scratch/haproxy.cfg"
haproxy -c -q -f "$scratch/haproxy.cfg"

# Broken copies are refused, each for its own reason.
expect_refused() {
  local what=$1 edit=$2
  sed "$edit" "$src/deploy/kubernetes/fleet.yaml" >"$scratch/broken.yaml"
  if out=$(check --fleet "$scratch/broken.yaml" 2>&1); then
    echo "FAIL: a manifest with $what was accepted" >&2
    exit 1
  fi
  echo "refused, $what: ${out%%$'\n'*}"
}
expect_refused "a replica count that is text" '0,/replicas: 2/s//replicas: "2"/'
expect_refused "a Service port no pod has" 's/targetPort: redis/targetPort: rediss/'
expect_refused "a planner without Redis" 's/--redis, "radsearch-redis:6379", --metrics-listen, "0.0.0.0:9464"]/--metrics-listen, "0.0.0.0:9464"]/'
expect_refused "a kind Kubernetes lacks" 's/kind: PodDisruptionBudget/kind: PodDisruptionBudgets/'
expect_refused "one planner" '0,/replicas: 2/s//replicas: 1/'
expect_refused "a store only one node may mount" 's/accessModes: \[ReadWriteMany\]/accessModes: [ReadWriteOnce]/'
echo "manifests valid"
