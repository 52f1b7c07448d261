#!/usr/bin/env bash
# Installs exactly the Debian 12 packages rangesift needs to build and test.
#   install-build-deps.sh            host (amd64) build, tests and benchmarks
#   install-build-deps.sh arm64      additionally the aarch64 cross toolchain + arm64 multiarch libraries
# Idempotent: packages already present are skipped by apt.
set -euo pipefail

want_arm64=0
for arg in "$@"; do
  case "$arg" in
    arm64) want_arm64=1 ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    *) echo "install-build-deps.sh: unknown argument '$arg' (expected: arm64)" >&2; exit 2 ;;
  esac
done

# Product build (the daemon and its libraries link only these).
host_pkgs=(
  build-essential cmake ninja-build pkg-config git
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libeigen3-dev
  libiceoryx-posh-dev libiceoryx-hoofs-dev iceoryx
  libaravis-dev libusb-1.0-0-dev libv4l-dev libsystemd-dev
  libhwy-dev libhnswlib-dev
  libtomlplusplus-dev libcli11-dev
  libzstd-dev  # optional zstd compression of recordings (src/record)
  cyclonedds-dev cyclonedds-tools  # optional DDS output, ROS 2 reach, remote workers (src/dds); idlc compiles its IDL
)
# Tests and benchmarks only: references we compare against, never linked into the daemon.
test_pkgs=(
  libgtest-dev libgmock-dev libbenchmark-dev
  libopencv-features2d-dev libvlfeat-dev
  clang libclang-rt-14-dev
  python3 iproute2 util-linux
  # packaging checks (image/ci-package.sh): lintian on the .deb, mmdebstrap for the clean-root install test and
  # the arm64 image (arch-test: mmdebstrap's check that a foreign architecture runs, a Recommends we do not pull)
  lintian mmdebstrap arch-test
  gnuplot-nox  # bench/: renders the PNG plots of the thesis-reproduction benchmarks (no X, no network)
  # container boot of the clean root (image/clean-root-test.sh): systemd runs the sandboxed service
  systemd-container
)
cross_pkgs=(
  g++-aarch64-linux-gnu qemu-user-static binfmt-support
  # the arm64 image's boot test (image/boot-test.sh)
  qemu-system-arm
)
arm64_libs=(
  libopencv-core-dev:arm64 libopencv-imgproc-dev:arm64
  libeigen3-dev
  libgtest-dev:arm64 libsystemd-dev:arm64 libusb-1.0-0-dev:arm64 libv4l-dev:arm64
  libaravis-dev:arm64 libhwy-dev:arm64
  # the taps in the arm64 package (rangesift-tap-publisher, /usr/libexec/rangesift/)
  libiceoryx-posh-dev:arm64 libiceoryx-hoofs-dev:arm64
  # off-robot workers and the ROS 2 detections topic on the board (src/dds); idlc is the host's (cyclonedds-tools)
  cyclonedds-dev:arm64
)

export DEBIAN_FRONTEND=noninteractive
apt_install() { apt-get install -y -qq --no-install-recommends "$@"; }

if [ "$(id -u)" -ne 0 ]; then
  echo "install-build-deps.sh: run as root (apt-get install)" >&2
  exit 1
fi

missing=()
for p in "${host_pkgs[@]}" "${test_pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "$want_arm64" = 1 ]; then
  dpkg --print-foreign-architectures | grep -qx arm64 || { dpkg --add-architecture arm64; missing+=(__update__); }
  for p in "${cross_pkgs[@]}" "${arm64_libs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
fi
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-build-deps.sh: all packages present"
  exit 0
fi
apt-get update -qq
pkgs=()
for p in "${missing[@]}"; do [ "$p" = __update__ ] || pkgs+=("$p"); done
apt_install "${pkgs[@]}"
