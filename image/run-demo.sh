#!/usr/bin/env bash
# The README's first command: on a fresh Debian 12 machine (as root) installs what is missing, builds the
# Release tree and runs the shipped demo — rangesiftd on config/demo.toml with the synthetic camera source
# (no cameras needed) — for a bounded time, printing recognitions as they arrive and a summary.
#   image/run-demo.sh [SECONDS]      default 20 s; Ctrl-C stops earlier
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
./image/install-build-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)"
# The build tree holds the demo config with its photographs and the databases built from them (target rangesift_demo).
exec ./build/release/src/tools/rangesift demo --seconds "$seconds"
