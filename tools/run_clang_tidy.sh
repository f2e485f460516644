#!/usr/bin/env bash
# clang-tidy with the repository's curated checks (.clang-tidy) over every source file of
# engine/ and server/, from a build tree's compile_commands.json (the build must have run: the
# generated proto headers are included). Any finding fails (CI: .ci/run).
#   tools/run_clang_tidy.sh [BUILD_DIR]     (default: build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(realpath "${1:-$root/build}")
[ -f "$build/compile_commands.json" ] ||
  { echo "run_clang_tidy: no $build/compile_commands.json (configure and build first)" >&2; exit 1; }
runner=$(command -v run-clang-tidy-14 || command -v run-clang-tidy || true)
if [ -z "$runner" ]; then
  echo "run_clang_tidy: no run-clang-tidy (Debian: apt-get install clang-tidy)" >&2
  exit 1
fi
cd "$root"
mapfile -t files < <(git ls-files 'engine/*.cc' 'server/*.cc' | sed "s#^#$root/#")
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
# the build is GCC's: clang does not know -Wshadow=local, which -Werror would make an error
"$runner" -p "$build" -j "${SABODEM_JOBS:-2}" -quiet -extra-arg=-Wno-unknown-warning-option \
  "${files[@]}" > "$log" 2>&1 || status=$?
findings=$(grep -cE '(warning|error): ' "$log" || true)
if [ "$status" -ne 0 ] || [ "$findings" -ne 0 ]; then
  grep -E -A3 '(warning|error): ' "$log" >&2 || cat "$log" >&2
  echo "run_clang_tidy: $findings finding(s) in ${#files[@]} files" >&2
  exit 1
fi
echo "run_clang_tidy: ${#files[@]} files of engine/ and server/, no finding"
