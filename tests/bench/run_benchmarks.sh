#!/usr/bin/env bash
# Runs the peer kit (../shared/peers: LAMMPS, LIGGGHTS, YADE on the `chute` scene) and then
# sabodem's bench_engine on the same initial states, in one session on one machine, so the figures
# compare as ratios (docs/benchmarks.md); then the paper's case through bench_engine --case.
#   bash tests/bench/run_benchmarks.sh OUTDIR [BUILD_DIR]
# Env: REPS (peer repetitions, default 1), NS (peer sizes, default "1000 8000"),
#      CASES=0 skips the paper's case.
set -euo pipefail
out=${1:?usage: run_benchmarks.sh OUTDIR [BUILD_DIR]}
build=${2:-build}
kit=$(cd "$(dirname "$0")/../../.." && pwd)/shared/peers
[ -d "$kit" ] || kit=$(cd "$(dirname "$0")/../.." && pwd)/../shared/peers
mkdir -p "$out"
out=$(cd "$out" && pwd)
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)" | tee "$out/machine.txt"
REPS=${REPS:-1} NS=${NS:-"1000 8000"} bash "$kit/run_all.sh" "$out/peers" | tee "$out/peers.log"
/usr/bin/python3 "$kit/analyze.py" "$out/peers" | tee "$out/peers.md"
# sabodem on the same files (run_all.sh wrote init_N1000/8000 into its folder), and 64 000
(cd "$out/peers" && /usr/bin/python3 "$kit/gen_init.py" 64000 > /dev/null)
"$build/tests/bench_engine" --data "$out/peers" --n 1000,8000 --threads 1,2 --json | tee "$out/sabodem.txt"
"$build/tests/bench_engine" --data "$out/peers" --n 64000 --settle 5000 --timed 5000 --threads 1,2 --json | tee -a "$out/sabodem.txt"
if [ "${CASES:-1}" != 0 ]; then
  root=$(cd "$(dirname "$0")/../.." && pwd)
  "$build/tests/bench_engine" --case "$root/cases/flume-1-40.json" --threads 1,2 --json | tee "$out/case.txt"
fi
