#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (as root), builds every configuration and runs every test:
#   host Release (-Werror) + all tests + benchmark smoke runs, clang-format/clang-tidy checks,
#   ASan+UBSan on the unit, functional and concurrency tests, TSan on the concurrency tests, the aarch64 cross build with its unit tests under qemu, the libFuzzer targets,
#   the packages (amd64 + arm64 .deb, lintian, clean-root install, unit checks) and the arm64 image's qemu boot test.
# This is the README's test command and exactly what .ci/run calls. Exits non-zero if anything fails.
#   RANGESIFT_SKIP="asan tsan aarch64 lint fuzz package"   skip phases (developer convenience; CI skips nothing)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs=$(nproc)
skip=" ${RANGESIFT_SKIP:-} "
summary=()

phase() {  # phase NAME COMMAND...: runs, times and records one phase
  local name=$1
  shift
  if [[ "$skip" == *" $name "* ]]; then
    summary+=("$(printf '%-10s skipped' "$name")")
    return 0
  fi
  echo "=== phase $name: $*"
  local t0=$SECONDS
  "$@"
  summary+=("$(printf '%-10s %4ds' "$name" $((SECONDS - t0)))")
}

deps() { ./image/install-build-deps.sh arm64; }

host() {
  cmake --preset release
  cmake --build --preset release -j"$jobs"
  # "package" tests need the .deb and a clean root: image/ci-package.sh runs them.
  ctest --preset release -j"$jobs" -LE "bench-smoke|package" --timeout 600
  ctest --preset release -L bench-smoke --timeout 600
}

lint() {
  local files
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
  clang-format --dry-run -Werror "${files[@]}"
  # The release build's compile database, with the flag clang 14 spells differently (it knows C++23 as c++2b).
  mkdir -p build/tidy
  sed -e 's/-std=c++23/-std=c++2b/g' build/release/compile_commands.json > build/tidy/compile_commands.json
  # Blocking: the real-time foundation (rings, pool, clock, logging) must stay clean.
  mapfile -t files < <(git ls-files 'src/base/*.cpp' 'src/ipc/*.cpp')
  printf '%s\n' "${files[@]}" | xargs -P "$jobs" -n 4 clang-tidy -p build/tidy --quiet
}

asan() {
  # Every unit, functional and concurrency test again, built with ASan+UBSan (-O1, asserts on; any report fails).
  cmake --preset asan
  cmake --build --preset asan -j"$jobs"
  # Sanitizer builds are slower: the ring fuzzers use fewer items (still hundreds of thousands).
  RANGESIFT_FUZZ_ITEMS=300000 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --preset asan -j"$jobs" -LE "bench-smoke|package" --timeout 900
}

tsan() {
  cmake --preset tsan
  # The rings, the pool, and start/stop loops of the whole demo pipeline in-process (which needs the demo database).
  cmake --build --preset tsan -j"$jobs" --target test_ipc test_pool test_daemon_start_stop rangesift_demo
  RANGESIFT_FUZZ_ITEMS=300000 TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
    ctest --preset tsan -j"$jobs" -L concurrency --timeout 900
}

fuzz() {
  # libFuzzer targets (clang, ASan+UBSan): each runs for RANGESIFT_FUZZ_SECONDS (preset: 45) from its committed
  # seed corpus; a crash leaves its input in build/fuzz/tests/fuzz/crash-* (add it to the corpus as a regression seed).
  cmake --preset fuzz
  cmake --build --preset fuzz -j"$jobs" --target fuzzers
  ctest --preset fuzz -j"$jobs" -R "^fuzz_" --timeout 600
}

aarch64() {
  cmake --preset aarch64
  cmake --build --preset aarch64 -j"$jobs"
  # Pure-computation unit tests under qemu user emulation (CMAKE_CROSSCOMPILING_EMULATOR). qemu timings are
  # not benchmarks; functional tests need the host's services and are run natively above.
  # The GigE tests need a network namespace and a packet socket, which qemu user emulation does not give; qemu user
  # also refuses setsockopt(IP_MULTICAST_IF) ("Protocol not available"), so the multicast socket test runs natively only.
  # The daemon start/stop loops (concurrency) run the whole pipeline: a functional test in all but label, natively.
  RANGESIFT_FUZZ_ITEMS=100000 ctest --preset aarch64 -j"$jobs" -L "unit|concurrency" \
    -E "^AravisGige|^UdpSender\.MulticastTtlLoopAndInterfaceAreSetAsConfigured|^DaemonStartStop\." --timeout 900
}

package() {
  # image/ci-package.sh: the amd64 .deb from build/release (host phase), its package-label tests, lintian (no
  # errors), Depends: against the linked libraries, the clean Debian 12 root install + run + container boot, and
  # systemd-analyze verify (any output fails) / security (printed, <= 3.0). With the aarch64 cross build of the
  # earlier phase also the arm64 .deb, the virt image (mmdebstrap) and its qemu-system-aarch64 boot test.
  # Downloaded/built bases are cached under build/ only (a fresh clone rebuilds them).
  local args=()
  [ -f build/aarch64/CMakeCache.txt ] && args+=(--image)
  ./image/ci-package.sh "${args[@]}"
}

phase deps deps
phase host host
phase lint lint
phase asan asan
phase tsan tsan
phase aarch64 aarch64
phase fuzz fuzz
phase package package
echo "=== phase times"
printf '%s\n' "${summary[@]}"
echo "all phases passed"
