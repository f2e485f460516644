#!/usr/bin/env bash
# What running a member costs on each executor beyond the member itself: the same sweep (a
# case of a few milliseconds, so that the engine's time is next to nothing) through a server
# with the local executor and through one with the Slurm executor on a one-node Slurm of its
# own (tests/slurm/slurm_cluster.sh; root, Debian's slurm-wlm and munge). Prints the sweep's
# wall time and the time per member, and, for a member of real length, both beside its engine
# time. docs/benchmarks.md, "Sweeps on Slurm".
#   bash tests/bench/executor_overhead.sh [BUILD_DIR] [POINTS]
set -euo pipefail
build=${1:-build} points=${2:-12}
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$build" && pwd)
work=$(mktemp -d /tmp/sabodem-executor-bench-XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  bash "$here/tests/slurm/slurm_cluster.sh" stop "$work/cluster" || true
}
trap cleanup EXIT
bash "$here/tests/slurm/slurm_cluster.sh" start "$work/cluster" > /dev/null
export SLURM_CONF=$work/cluster/slurm.conf
cpus=$(nproc)
port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
serve() {  # name, flags...
  local name=$1 p
  shift
  p=$(port)
  "$build/server/sabodem-server" --listen "127.0.0.1:$p" --data-dir "$work/$name" "$@" \
    > "$work/$name.log" 2>&1 &  # not this function's stdout: $(serve) would wait on it
  pids+=($!)
  for _ in $(seq 100); do
    "$build/client/sabodem" --server "127.0.0.1:$p" health > /dev/null 2>&1 && break
    sleep 0.1
  done
  echo "127.0.0.1:$p"
}
local_addr=$(serve local --workers "$cpus")
slurm_addr=$(serve slurm --executor slurm --slurm-cpus-per-task 1 --slurm-poll-s 0.5)

case_of() {  # end time (s) -> a case file
  local f=$work/case-$1.json
  sed "s/\"end_time_s\": [0-9.]*/\"end_time_s\": $1/" "$here/tests/bench/executor_overhead_case.json" > "$f"
  echo "$f"
}
sweep() {  # server, case, label
  local t0 t1
  t0=$(date +%s.%N)
  "$build/client/sabodem" --server "$1" --plain sweep "$2" --vary "seed=1..$points" \
    --out "$work/out-$3" > "$work/$3.out" 2>&1
  t1=$(date +%s.%N)
  echo "$t0 $t1" | awk '{printf "%.1f", $2 - $1}'
}
printf "%-8s %-10s %8s %10s %14s\n" executor "case" points "wall (s)" "per member (s)"
for end in 0.01 1.0; do
  c=$(case_of $end)
  for ex in local slurm; do
    addr=$local_addr
    [ $ex = slurm ] && addr=$slurm_addr
    w=$(sweep "$addr" "$c" "$ex-$end")
    per=$(echo "$w $points $cpus" | awk '{printf "%.2f", $1 * $3 / $2}')
    printf "%-8s %-10s %8d %10s %14s\n" $ex "end $end s" "$points" "$w" "$per"
  done
done
echo "(per member: wall x $cpus slots / points: the time each member holds a core, on $cpus cores)"
