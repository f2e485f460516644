#!/usr/bin/env bash
# Every C++ file git tracks is as clang-format (Debian's 14, the repository's .clang-format)
# writes it; the files that are not are listed and the check fails (CI: .ci/run).
#   tools/check_format.sh          check
#   tools/check_format.sh --fix    rewrite them in place
set -euo pipefail
cd "$(dirname "$0")/.."
format=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$format" ]; then
  echo "check_format: no clang-format (Debian: apt-get install clang-format)" >&2
  exit 1
fi
mapfile -t files < <(git ls-files '*.h' '*.cc' '*.cpp')
if [ "${1:-}" = --fix ]; then
  "$format" -i "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  "$format" --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  printf 'check_format: not as clang-format writes it: %s\n' "${bad[@]}" >&2
  echo "check_format: tools/check_format.sh --fix rewrites them" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files as clang-format ($("$format" --version | grep -o '[0-9][0-9.]*' | head -1)) writes them"
