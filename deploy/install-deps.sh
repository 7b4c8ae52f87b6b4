#!/usr/bin/env bash
# Installs the Debian 12 packages radsearch builds and tests with.
# Idempotent: installs only what is missing and prints nothing when all is there.
# redis-server, haproxy and prometheus (for promtool) are installed for the tests, which start
# their own on 127.0.0.1: the packages' own daemons are neither started nor enabled here.
# Node's kubernetes-models package (the Kubernetes manifests' offline check) goes into
# tests/deploy/kubernetes/node_modules from the npm registry.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libspdlog-dev libfmt-dev
  libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc grpc-proto libssl-dev
  python3-grpcio python3-protobuf
  libhiredis-dev prometheus-cpp-dev redis-server haproxy prometheus
)

daemons=(redis-server haproxy prometheus)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
# The manifests' check needs Node (not where only this script is, as in a container build).
node_check="$here/tests/deploy/kubernetes"
if [ -f "$node_check/package.json" ] && ! command -v npm >/dev/null; then
  missing+=(nodejs npm)
fi

if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # No package starts its daemon while this runs (invoke-rc.d asks policy-rc.d).
  policy=/usr/sbin/policy-rc.d
  own_policy=
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$policy" >/dev/null
    $SUDO chmod +x "$policy"
    own_policy=1
  fi
  trap 'if [ -n "$own_policy" ]; then $SUDO rm -f "$policy"; fi' EXIT
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  if [ -d /run/systemd/system ]; then
    for d in "${daemons[@]}"; do
      if printf '%s\n' "${missing[@]}" | grep -qx "$d"; then
        $SUDO systemctl disable "$d" >/dev/null 2>&1 || true
      fi
    done
  fi
  echo "install-deps: done"
fi

if [ -f "$node_check/package.json" ] && [ ! -d "$node_check/node_modules/kubernetes-models" ]; then
  echo "install-deps: installing the npm packages of tests/deploy/kubernetes"
  npm ci --prefix "$node_check" --no-audit --no-fund --loglevel=error >/dev/null
fi
