#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (as root), builds every configuration and runs every test:
#   host Release (-Werror) + all tests + benchmark smoke runs, format/lint checks,
#   ASan+UBSan, TSan on the concurrency tests, the aarch64 cross build with its unit tests under qemu.
# This is the README's test command and exactly what .ci/run calls. Exits non-zero if anything fails.
#   RANGESIFT_SKIP="asan tsan aarch64 lint"   skip phases (developer convenience; CI skips nothing)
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
  ctest --preset release -j"$jobs" -LE bench-smoke --timeout 600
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
  # Advisory for the rest until its findings are worked off: printed and counted, not failing the run.
  mapfile -t files < <(git ls-files 'src/*.cpp' 'drivers/*.cpp' | grep -v -e '^src/base/' -e '^src/ipc/')
  local findings
  findings=$(printf '%s\n' "${files[@]}" | xargs -P "$jobs" -n 4 clang-tidy -p build/tidy --quiet \
               --warnings-as-errors='' 2>/dev/null | grep -c 'warning:' || true)
  echo "clang-tidy (advisory, outside src/base and src/ipc): ${findings} findings"
}

asan() {
  cmake --preset asan
  cmake --build --preset asan -j"$jobs"
  # Sanitizer builds are slower: the ring fuzzers use fewer items (still hundreds of thousands).
  RANGESIFT_FUZZ_ITEMS=300000 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --preset asan -j"$jobs" -LE "bench-smoke|slow" --timeout 900
}

tsan() {
  cmake --preset tsan
  cmake --build --preset tsan -j"$jobs"
  RANGESIFT_FUZZ_ITEMS=300000 TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
    ctest --preset tsan -j"$jobs" -L concurrency --timeout 900
}

fuzz() {
  # libFuzzer targets (clang): each runs for RANGESIFT_FUZZ_SECONDS from its committed seed corpus.
  cmake --preset fuzz
  cmake --build --preset fuzz -j"$jobs"
  ctest --preset fuzz -j"$jobs" --timeout 600
}

aarch64() {
  cmake --preset aarch64
  cmake --build --preset aarch64 -j"$jobs"
  # Pure-computation unit tests under qemu user emulation (CMAKE_CROSSCOMPILING_EMULATOR). qemu timings are
  # not benchmarks; functional tests need the host's services and are run natively above.
  RANGESIFT_FUZZ_ITEMS=100000 ctest --preset aarch64 -j"$jobs" -L "unit|concurrency" --timeout 900
}

phase deps deps
phase host host
phase lint lint
phase asan asan
phase tsan tsan
phase fuzz fuzz
phase aarch64 aarch64

echo "=== phase times"
printf '%s\n' "${summary[@]}"
echo "all phases passed"
