#!/usr/bin/env bash
# Builds the project with AddressSanitizer + UndefinedBehaviorSanitizer under Clang, with the
# libFuzzer targets, in a tree of its own, and runs there the tests of the code that parses
# untrusted input and of the engine: the unit, verification and fuzz tests (each fuzzer a 60 s
# smoke over the case-file parser and the record log reader). A sanitizer report fails the test
# it happens in. This is what CI runs (.ci/run).
#
#   bash tests/sanitize/run.sh [--all] [TREE]   (default TREE: build-sanitize, beside this checkout)
#
# --all builds everything and also runs the service tests (a real server on loopback) under the
# sanitizers, one at a time, and the four longest verification tests (below): about 30 minutes
# more on 2 cores, so not in CI; run it before a release or after a change to the service's
# threads or streams, or to the engine's threads (README, "Tests").
#
# Environment: SABODEM_JOBS (build jobs, default 2). Run as root on a fresh Debian 12 machine:
# it installs what is missing first.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
all=no
if [ "${1:-}" = --all ]; then
  all=yes
  shift
fi
tree=$(realpath -m "${1:-$root/build-sanitize}")
jobs=${SABODEM_JOBS:-2}

# clang-14: the compiler; libclang-rt-14-dev: its ASan, UBSan and libFuzzer runtimes;
# llvm-14: llvm-symbolizer, without which reports have addresses instead of file:line.
packages=(clang-14 libclang-rt-14-dev llvm-14)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "run.sh: missing ${missing[*]}; run as root to install them" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
fi
bash "$root/deploy/install-deps.sh"

export ASAN_SYMBOLIZER_PATH=/usr/bin/llvm-symbolizer-14
# abort_on_error: a report ends the process with SIGABRT, which no test harness mistakes for a
# pass. Set for the build too: gtest_discover_tests runs each test binary once while building.
# log_path: the service tests run sabodem-server with its stderr in a server.log that no test
# reads, and ignore how it exits, so a report from the server would pass unseen. Every process
# writes its reports to a file here instead, and any file there fails the run.
reports="$tree/sanitizer-reports"
rm -rf "$reports"
mkdir -p "$reports"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:log_path=$reports/report"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$reports/report"

start=$SECONDS
# -O1 and line tables only: what ASan's reports need (file:line in every frame), and less to
# compile than -O2 -g (this tree's build and tests: 473 s and 562 s on 2 cores, 2026-12-25)
CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$tree" \
  -DSABODEM_SANITIZE=ON -DSABODEM_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG"
if [ "$all" = yes ]; then
  cmake --build "$tree" -j"$jobs"
else
  # what the unit, verification and fuzz labels run, not the service's programs and benchmarks
  cmake --build "$tree" -j"$jobs" --target engine_unit engine_verification server_unit \
    client_unit sabodem fuzz_case_json fuzz_record_log record_log_seeds
fi
built=$SECONDS
echo "run.sh: configured and built in $((built - start)) s"

# Anchored: -L is a regular expression, and a bare "verification" also selects
# verification-long (minutes natively, far longer under the sanitizers).
# The unit, verification and fuzz tests compute and time nothing, so they share the two cores
# (-j2: the sanitizers make them 15-60 times slower; one at a time they were 1441 s of a 2980 s
# run on the CI machine of 2026-12-21). The service tests run one at a time: several of them
# start a server, measure its engine's speed or wait on a queue, and two beside each other would
# test the machine's load.
rc=0
# Four verification tests are whole simulations run several times over (every thread count, a
# resume at every moment, 10^5 steps of an undamped frame): 11.5 of the 19 CPU-minutes of this
# stage under the sanitizers (2026-12-25), for code the other 82 run too. They run natively in
# every CI run, and here with --all.
long='^(MultiRate\.UndampedBeamAndBouncingBoulderKeepTheirEnergy|Determinism\.AnyThreadCountGivesTheSameStateAsOne_.*|CheckpointTest\.ResumedRunIsBitwiseTheUninterruptedOne_AtEveryMoment)$'
skip=()
[ "$all" = yes ] || skip=(-E "$long")
ctest --test-dir "$tree" --output-on-failure --no-tests=error -j2 -L '^(unit|verification|fuzz)$' \
  "${skip[@]}" || rc=$?
if [ "$all" = yes ]; then
  ctest --test-dir "$tree" --output-on-failure --no-tests=error -L '^service$' || rc=$?
fi
echo "run.sh: tests ran in $((SECONDS - built)) s"
shopt -s nullglob
found=("$reports"/report.*)
if [ ${#found[@]} -gt 0 ]; then
  for f in "${found[@]}"; do
    echo "=== $f"
    cat "$f"
  done
  echo "run.sh: ${#found[@]} sanitizer report(s) in $reports" >&2
  [ "$rc" -ne 0 ] || rc=1
fi
exit "$rc"
