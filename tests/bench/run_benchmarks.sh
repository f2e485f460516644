#!/usr/bin/env bash
# Runs the peer kit (../shared/peers: LAMMPS, LIGGGHTS, YADE on the `chute` scene) and then
# sabodem's bench_engine on the same initial states, in one session on one machine, so the figures
# compare as ratios (docs/benchmarks.md).
#   bash tests/bench/run_benchmarks.sh OUTDIR [BUILD_DIR]
# Env: REPS (peer repetitions, default 1), NS (peer sizes, default "1000 8000").
set -euo pipefail
out=${1:?usage: run_benchmarks.sh OUTDIR [BUILD_DIR]}
build=${2:-build}
kit=$(cd "$(dirname "$0")/../../.." && pwd)/shared/peers
[ -d "$kit" ] || kit=$(cd "$(dirname "$0")/../.." && pwd)/../shared/peers
mkdir -p "$out"
out=$(cd "$out" && pwd)
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)" | tee "$out/machine.txt"
REPS=${REPS:-1} NS=${NS:-"1000 8000"} bash "$kit/run_all.sh" "$out/peers" | tee "$out/peers.log"
# sabodem on the same files (run_all.sh wrote init_N1000/8000 into its folder), and 64 000
(cd "$out/peers" && /usr/bin/python3 "$kit/gen_init.py" 64000 > /dev/null)
"$build/tests/bench_engine" --data "$out/peers" --n 1000,8000 | tee "$out/sabodem.txt"
"$build/tests/bench_engine" --data "$out/peers" --n 64000 --settle 5000 --timed 5000 | tail -1 | tee -a "$out/sabodem.txt"
