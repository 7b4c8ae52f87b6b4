#!/bin/sh
# The image's entry point. Before a server (radsearch-planner or radsearch-trainer) starts, it
# adds the shipped model versions that the store ($RADSEARCH_STORE, /var/lib/radsearch/store by
# default) lacks. Then it runs the command as process 1, so that the command gets the
# container's SIGTERM and stops cleanly. Other commands (radsearch, radsearch-lab) run as given.
set -e
seed=0
case "${1:-}" in
  radsearch-planner | radsearch-trainer) seed=1 ;;
esac
for arg in "$@"; do
  case "$arg" in
    -h | --help | --version) seed=0 ;;  # The server will not start.
  esac
done
if [ $seed = 1 ]; then
  radsearch-seed-store /usr/local/share/radsearch/pretrained \
    "${RADSEARCH_STORE:-/var/lib/radsearch/store}"
fi
exec "$@"
