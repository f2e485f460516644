#!/usr/bin/env bash
# The Kubernetes manifests (deploy/kubernetes/*.yaml) pass tests/install/kubernetes/validate.js
# (the OpenAPI schema, unknown fields, cross-references, the server's and CLI's real flags), and
# broken copies of them do not, each for its own reason (tests/install/kubernetes/mutants.js).
# Offline apart from `npm ci` (the npm registry or a warm npm cache); no cluster needed.
#   kubernetes_test.sh SOURCE_DIR WORK_DIR
# Writes only under WORK_DIR (node_modules, the broken copies); never into SOURCE_DIR.
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: kubernetes_test.sh SOURCE_DIR WORK_DIR" >&2
  exit 2
fi
src=$(cd "$1" && pwd)
work=$2
here=$src/tests/install/kubernetes

for tool in node npm; do
  if ! command -v "$tool" > /dev/null; then
    echo "kubernetes_test: FAIL: $tool is not installed; this test needs Node.js >= 18 and npm" \
      "(Debian: apt-get install nodejs npm)" >&2
    exit 1
  fi
done
if ! node -e 'process.exit(Number(process.versions.node.split(".")[0]) >= 18 ? 0 : 1)'; then
  echo "kubernetes_test: FAIL: node $(node --version) is too old; kubernetes-models 4 and this test need >= 18" >&2
  exit 1
fi

work=$(realpath -m "$work")
case "$work/" in                                      # a build tree inside the clone is fine
  "$src/"|"$src/deploy/"*|"$src/tests/"*|"$src/cases/"*)
    echo "kubernetes_test: WORK_DIR $work is in the sources; give a build or temporary directory" >&2
    exit 2 ;;
esac
mkdir -p "$work"
start=$(date +%s.%N)
cp "$here/package.json" "$here/package-lock.json" "$here/validate.js" "$here/mutants.js" "$work/"
# exactly the locked versions; no install scripts (none of them has one)
( cd "$work" && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error )
installed=$(date +%s.%N)

# the manifests as they are
node "$work/validate.js" --source-dir "$src" "$src/deploy/kubernetes"

# the broken copies, all in one run of validate.js (--each: one set per directory)
rm -rf "$work/mutants"
node "$work/mutants.js" "$src/deploy/kubernetes" "$work/mutants"
names=()
while IFS=$'\t' read -r name _; do names+=("$name"); done < "$work/mutants/mutants.tsv"
set +e
node "$work/validate.js" --source-dir "$src" --each "${names[@]/#/$work/mutants/}" > "$work/mutants/report.txt" 2>&1
rc=$?
set -e
if [ $rc -gt 1 ]; then
  cat "$work/mutants/report.txt"
  echo "kubernetes_test: FAIL: validate.js --each exited $rc" >&2
  exit 1
fi
# split the report: DIR.out holds the part from "=== DIR" to "--- DIR: ..."
awk '/^=== / { if (f) close(f); f = substr($0, 5) ".out" } f { print > f }' "$work/mutants/report.txt"
failed=0
n=0
everywhere=0
while IFS=$'\t' read -r name expect absent; do
  n=$((n + 1))
  out=$(cat "$work/mutants/$name.out" 2> /dev/null || true)
  verdict=ok
  summary=$(tail -n 1 <<< "$out")
  if [ -z "$out" ]; then
    verdict="not in the report"
  elif [ "$name" = roundtrip ]; then
    [[ $summary == *": ok: "* ]] || verdict="should pass"
  elif [[ $summary != *" problem"* ]]; then
    verdict="should be rejected"
  fi
  if [ "$verdict" = ok ] && ! grep -qF -- "$expect" <<< "$out"; then
    verdict="output lacks: $expect"
  fi
  if [ "$verdict" = ok ] && [ "$absent" != - ] && grep -qF -- "$absent" <<< "$out"; then
    verdict="output has: $absent"
  fi
  if [ "$verdict" = ok ] && [[ $name == unknown-field-* ]]; then
    everywhere=$((everywhere + 1))            # one line for all of these, below
  elif [ "$verdict" = ok ]; then
    printf '  %-34s %s\n' "$name" "$(grep -F -m1 -- "$expect" <<< "$out" | sed 's/^[^[]*\(\[[a-z]*\] \)/\1/' | cut -c1-110)"
  else
    failed=$((failed + 1))
    echo "  $name: FAIL: $verdict"
    printf '      %s\n' "${out//$'\n'/$'\n'      }"
  fi
done < "$work/mutants/mutants.tsv"
printf '  %-34s %s\n' "unknown-field-*" "[fields] an unknown field put into each object of the manifests in turn: $everywhere rejected at its path"
end=$(date +%s.%N)
awk -v a="$start" -v b="$installed" -v c="$end" \
  'BEGIN { printf "kubernetes_test: npm ci %.1f s, checks %.1f s\n", b - a, c - b }'
if [ "$everywhere" -eq 0 ]; then
  failed=$((failed + 1))
  echo "  unknown-field-*: FAIL: mutants.js made none of these"
fi
if [ $failed -ne 0 ]; then
  echo "kubernetes_test: FAIL: $failed of $n broken copies not caught as they should be" >&2
  exit 1
fi
echo "kubernetes_test: ok ($n copies: 1 passes, $((n - 1)) rejected, each for its own reason)"
