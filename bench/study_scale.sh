#!/usr/bin/env bash
# The study's own blending jobs (examples/study-*.yaml: lab 3 L V-blender, 178,923 particles;
# pilot 10 L double cone, 692,647; pilot 10 L V-blender, 802,206) run end to end through
# `blendsim run` (planning, filling, settling, rotation, bins, HDF5 output), cut short: the
# full 360 s takes ~10^8 steps. Prints per job the particles, time step, wall time of the
# filling (plan + placement, before the first step) and of the steps, particle-steps per
# second over the steps, and peak RSS per particle.
#
# usage: bench/study_scale.sh [--build DIR] [--work DIR] [--threads N] [--settle S]
#                             [--blend S] [JOB...]
#   JOB: lab-v-3l pilot-double-cone-10l pilot-v-10l (default: all three)
#   --settle S  simulated settling time, s (default 0.005; the specs say 2)
#   --blend S   simulated blending time, s (default 0.01; the specs say 360)
#   --threads N (default: all cores)
# Needs /usr/bin/time; build the client first: cmake --build build-dem --target blendsim
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$ROOT/build-dem
WORK=""
THREADS=0
SETTLE_S=0.005
BLEND_S=0.01
JOBS=()
while (($#)); do
  case $1 in
    --build) BUILD=$2; shift ;;
    --work) WORK=$2; shift ;;
    --threads) THREADS=$2; shift ;;
    --settle) SETTLE_S=$2; shift ;;
    --blend) BLEND_S=$2; shift ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
    *) JOBS+=("$1") ;;
  esac
  shift
done
((${#JOBS[@]})) || JOBS=(lab-v-3l pilot-double-cone-10l pilot-v-10l)
BUILD=$(cd "$BUILD" && pwd)
CLI=$BUILD/client/blendsim
[[ -x $CLI ]] || { echo "build $CLI first (cmake --build $BUILD --target blendsim)"; exit 1; }
WORK=${WORK:-$BUILD/bench/study_scale}
mkdir -p "$WORK"

printf '%-24s %9s %9s %9s %8s %9s %12s %10s\n' job particles dt_s steps fill_s steps_s \
  p-steps/s RSS_B/p
for job in "${JOBS[@]}"; do
  src=$ROOT/examples/study-$job.yaml
  [[ -f $src ]] || { echo "unknown job $job (no $src)"; exit 2; }
  spec=$WORK/$job.yaml
  # The same job, shortened: settling and blending times only; snapshots at the end.
  sed -e "s/^\(  duration_s:\).*/\1 $BLEND_S/" \
      -e "s/settle_max_s: [0-9.e+-]*/settle_max_s: $SETTLE_S/" \
      -e "s/^output:.*/output: {snapshot_interval_s: $BLEND_S, snapshots: true}/" "$src" >"$spec"
  out=$WORK/$job.out
  rm -rf "$out"
  # Non-tty progress lines come every 5 s; each carries the cumulative particle-steps/s.
  /usr/bin/time -f 'maxrss_kb=%M wall_s=%e' -o "$WORK/$job.time" \
    "$CLI" run "$spec" --out "$out" --threads "$THREADS" >"$WORK/$job.stdout" \
    2>"$WORK/$job.stderr" &
  pid=$!
  t0=$(date +%s.%N)
  t_first=""
  # The filling ends when the first progress line (phase "settling") appears.
  while kill -0 $pid 2>/dev/null; do
    if [[ -z $t_first ]] && grep -q settling "$WORK/$job.stderr" 2>/dev/null; then
      t_first=$(date +%s.%N)
    fi
    sleep 0.2
  done
  wait $pid || { echo "$job failed:"; tail -5 "$WORK/$job.stderr"; exit 1; }
  /usr/bin/python3 - "$WORK/$job" "$t0" "${t_first:-$t0}" "$job" <<'EOF'
import re, sys
base, t0, t_first, job = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
out = open(base + ".stdout").read()
n, dt = re.search(r"particles (\d+), time step ([0-9.e+-]+) s", out).groups()
n, dt = int(n), float(dt)
tm = dict(kv.split("=") for kv in open(base + ".time").read().split())
wall = float(tm["wall_s"])
lines = [l for l in open(base + ".stderr").read().splitlines() if "particle-steps/s" in l]
t_sim = float(re.search(r"t=([0-9.]+)/", lines[-1]).group(1))
steps = round(t_sim / dt)
# Steps' wall time: from the first progress line (the first step) to the exit, minus the
# output written at the end (small next to the steps at these sizes).
steps_s = wall - (t_first - t0)
print(f"{job:<24} {n:>9} {dt:>9.3g} {steps:>9} {t_first - t0:>8.1f} {steps_s:>9.1f} "
      f"{n * steps / steps_s:>12.3g} {float(tm['maxrss_kb']) * 1024 / n:>10.0f}")
EOF
done
