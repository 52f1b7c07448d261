#!/usr/bin/env bash
# CI entry for embedded delivery (tests/run-all.sh calls it after the host build): package build, lintian,
# dependency check, clean-root install + run, unit checks; optionally the arm64 image and its boot test.
#   image/ci-package.sh [--arm64] [--image]
#     --arm64   also package the aarch64 cross build (build/aarch64; configured + built if missing)
#     --image   also build the virt arm64 image and boot it under qemu-system-aarch64 (implies --arm64)
# RANGESIFT_PACKAGE_STEPS="..." limits the steps (amd64 tests arm64 lintian deps clean-root image boot). Prints the
# time of every step. As root. Exits non-zero if any step fails.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs=$(nproc)
want_arm64=0
want_image=0
for arg in "$@"; do
  case "$arg" in
    --arm64) want_arm64=1 ;;
    --image) want_arm64=1; want_image=1 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "ci-package.sh: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done
steps=" ${RANGESIFT_PACKAGE_STEPS:-amd64 tests arm64 lintian deps clean-root image boot} "
summary=()
step() {  # step NAME COMMAND...
  local name=$1
  shift
  if [[ "$steps" != *" $name "* ]]; then
    summary+=("$(printf '%-11s skipped' "$name")")
    return 0
  fi
  echo "=== package step $name"
  local t0=$SECONDS
  "$@"
  summary+=("$(printf '%-11s %4ds' "$name" $((SECONDS - t0)))")
}

deb_of() { ls -t "$root/build/$1"/rangesift_*_"$2".deb 2>/dev/null | head -1; }

package() {  # package PRESET ARCH
  [ -f "build/$1/CMakeCache.txt" ] || cmake --preset "$1"
  cmake --build "build/$1" -j"$jobs"
  rm -f "build/$1"/rangesift_*.deb
  (cd "build/$1" && cpack -G DEB)
  local deb
  deb=$(deb_of "$1" "$2")
  [ -n "$deb" ] || { echo "ci-package.sh: cpack wrote no $2 .deb in build/$1" >&2; return 1; }
  [ "$(dpkg-deb -f "$deb" Architecture)" = "$2" ] || { echo "ci-package.sh: $deb is not labelled $2" >&2; return 1; }
  dpkg-deb -I "$deb" | sed -n '/Package:/,$p'
}
lint() {  # lintian: errors fail, warnings are printed
  local deb
  for deb in "$@"; do
    lintian --fail-on error --tag-display-limit 0 "$deb"
  done
}

step amd64 package release amd64
# The `package` CTest label (tests/run-all.sh's host phase leaves it out): the run_unit.py harness self-test and the
# installed unit's ExecStart= on the demo config from a DESTDIR staging install of build/release.
step tests ctest --test-dir build/release -L package --output-on-failure --timeout 300
debs=("$(deb_of release amd64)")
if [ "$want_arm64" = 1 ]; then
  step arm64 package aarch64 arm64
  debs+=("$(deb_of aarch64 arm64)")
fi
step lintian lint "${debs[@]}"
step deps sh -c 'for d in "$@"; do ./image/check-deb-deps.sh "$d"; done' sh "${debs[@]}"
step clean-root ./image/clean-root-test.sh --deb "$(deb_of release amd64)"
if [ "$want_image" = 1 ]; then
  step image ./image/build-image.sh --board virt --deb "$(deb_of aarch64 arm64)"
  step boot ./image/boot-test.sh --board virt
fi

echo "=== package step times"
printf '%s\n' "${summary[@]}"
echo "package checks passed"
