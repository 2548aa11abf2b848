#!/usr/bin/env bash
# Side-by-side throughput of blendsim and LIGGGHTS 3.8 on the reference cases of
# ../shared/bench/liggghts (same mesh.stl, same particles, same time step, same physics:
# Hertz-Mindlin + tangential history + constant directional rolling friction, e = 0.3,
# mu_s = 0.4, mu_r = 0.2, G = 1e7 Pa, nu = 0.25, rho = 1500 kg/m^3, rotating mesh).
#
# Per case: gen.py writes mesh + lattice packing; LIGGGHTS (2 MPI ranks) settles the bed for
# SETTLE_S seconds of simulated time while the vessel rotates and writes prep.restart and a
# dump; LIGGGHTS then runs nwarm + nmeas steps from the restart on 1 and 2 ranks, blendsim the
# same from the dump (positions, velocities, vessel phase) on 1 and 2 threads. Prints
# particle-steps/s of both, their ratio, blendsim's 1->2 thread speed-up against the
# embarrassingly parallel ceiling of this machine, and memory per particle.
#
# usage: bench/dem_vs_liggghts.sh [--quick] [--build DIR] [--work DIR] [--steps N] [--warm N]
#                                 [--settle SECONDS] [--repeat N] [CASE...]
#   CASE: drum_mono_10k drum_mono_50k drum_poly_10k drum_poly_50k vb_mono_10k vb_mono_50k
#         vb_poly_50k drum_mono_2k (default: the drum cases and vb_mono_50k)
#   --quick: drum_mono_2k, short settle and measurement (the ctest `bench` entry)
#   --repeat N: measure every (case, threads) N times, interleaved, and report the best run of
#     each code and of the ceiling (default 3: shared virtual machines have noisy neighbours)
#   --pair: after each 2-thread run, also run two 1-thread blendsim runs of the case at once
#     (pinned to CPUs 0 and 1): the 1->2 ceiling of this very workload when nothing is shared
#     but the machine (caches, memory, power), printed next to the arithmetic loop's
# Needs /usr/bin/python3 with numpy, liggghts, mpirun, /usr/bin/time; build dem_case first:
#   cmake --build build-dem --target dem_case
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
REF=$(cd "$ROOT/../shared/bench/liggghts" && pwd)
BUILD=$ROOT/build-dem
WORK=""
NMEAS=2000
NWARM=500
SETTLE_S=0.15
REPEAT=3
PAIR=0
CASES=()
while (($#)); do
  case $1 in
    --quick) CASES=(drum_mono_2k); NMEAS=400; NWARM=100; SETTLE_S=0.04; REPEAT=1 ;;
    --repeat) REPEAT=$2; shift ;;
    --pair) PAIR=1 ;;
    --build) BUILD=$2; shift ;;
    --work) WORK=$2; shift ;;
    --steps) NMEAS=$2; shift ;;
    --warm) NWARM=$2; shift ;;
    --settle) SETTLE_S=$2; shift ;;
    -h|--help) sed -n 2,22p "$0"; exit 0 ;;
    *) CASES+=("$1") ;;
  esac
  shift
done
((${#CASES[@]})) || CASES=(drum_mono_10k drum_mono_50k drum_poly_10k drum_poly_50k vb_mono_50k)
BUILD=$(cd "$BUILD" && pwd)  # the runs cd into the work dir
WORK=${WORK:-$BUILD/bench/dem_vs_liggghts}
PY=/usr/bin/python3
DEM_CASE=$BUILD/bench/dem_case
[[ -x $DEM_CASE ]] || { echo "build $DEM_CASE first (cmake --build $BUILD --target dem_case)"; exit 1; }
command -v liggghts >/dev/null || { echo "liggghts not found"; exit 1; }
MPIRUN="mpirun --allow-run-as-root --oversubscribe -np"
mkdir -p "$WORK/cases" "$WORK/logs"
cp "$REF"/in.prep "$REF"/in.run "$REF"/mat_*.in "$REF"/casevars.py "$REF"/memwrap.sh "$WORK/"
cd "$WORK"

gen_args() {
  case $1 in
    drum_mono_2k) echo "drum --set mono --N 2000" ;;
    drum_mono_10k) echo "drum --set mono --N 10000" ;;
    drum_mono_50k) echo "drum --set mono --N 50000" ;;
    drum_poly_10k) echo "drum --set poly --N 10000" ;;
    drum_poly_50k) echo "drum --set poly --N 50000" ;;
    vb_mono_10k) echo "vblender --set mono --N 10000" ;;
    vb_mono_50k) echo "vblender --set mono --N 50000" ;;
    vb_poly_50k) echo "vblender --set poly --N 50000" ;;
    *) echo "unknown case $1" >&2; exit 1 ;;
  esac
}
source "$ROOT/bench/case_args.sh"

ceiling() { $DEM_CASE --ceiling --threads 2 | sed -n 's/.*speedup=\([0-9.]*\).*/\1/p'; }
RESULTS=()
for c in "${CASES[@]}"; do
  d=cases/$c
  [[ -f $d/case.json ]] || $PY "$REF/gen.py" $(gen_args "$c") --out "$d" >/dev/null
  nprep=$(case_settle_steps "$d" "$SETTLE_S")
  if [[ ! -f $d/prep.restart || ! -f $d/prep_${nprep}.dump ]]; then
    echo "== $c: LIGGGHTS settles the bed ($nprep steps, 2 ranks)" >&2
    $MPIRUN 2 liggghts -in in.prep $($PY casevars.py "$d" 2) -var nprep "$nprep" \
      -var ndump "$nprep" -log "$d/log.prep" >"$d/prep.out" 2>&1
  fi
  case_dem_args "$d" "$SETTLE_S"
  for ((rep = 1; rep <= REPEAT; rep++)); do for np in 1 2; do
    tag=${c}_np${np}_r$rep
    sleep 2  # let the previous run's processes (MPI ranks) finish and the cores go idle
    echo "== $c: LIGGGHTS $np rank(s), $NWARM + $NMEAS steps" >&2
    rm -f logs/$tag.time.*
    args="$($PY casevars.py "$d" $np) -var nwarm $NWARM -var nmeas $NMEAS -var tag $tag"
    if ((np == 1)); then
      ./memwrap.sh logs/$tag -in in.run $args -log logs/$tag.log >logs/$tag.out 2>&1
    else
      $MPIRUN $np ./memwrap.sh logs/$tag -in in.run $args -log logs/$tag.log >logs/$tag.out 2>&1
    fi
    lt=$(sed -n '/TIMED_RUN_BEGIN/,$p' logs/$tag.out | sed -n 's/^Loop time of \([0-9.eE+-]*\) on.* with \([0-9]*\) atoms.*/\1 \2/p' | head -1)
    rss=$(cat logs/$tag.time.* | sed -n 's/.*Maximum resident set size (kbytes): //p' | paste -sd+ | bc)
    sleep 2
    echo "== $c: blendsim $np thread(s), $NWARM + $NMEAS steps" >&2
    run_case() {  # THREADS [taskset prefix...]
      local threads=$1; shift
      "$@" $DEM_CASE "${DEM_ARGS[@]}" --threads "$threads" --warm "$NWARM" \
        --steps "$NMEAS"
    }
    b=$(run_case $np 2>logs/${tag}_blendsim.err)
    echo "$b" >logs/${tag}_blendsim.out
    ce=$(ceiling)
    echo "$ce" >logs/${tag}_ceiling.txt
    pair=0
    if ((PAIR && np == 2)); then
      echo "== $c: two 1-thread blendsim runs at once" >&2
      run_case 1 taskset -c 0 >logs/${tag}_pair0.out 2>/dev/null &
      run_case 1 taskset -c 1 >logs/${tag}_pair1.out 2>/dev/null
      wait
      pair=$(cat logs/${tag}_pair0.out logs/${tag}_pair1.out | sed -n 's/.* psps=\([0-9.e+]*\).*/\1/p' |
        $PY -c "import sys; v = [float(x) for x in sys.stdin.read().split()]; print(sum(v) if len(v) == 2 else 0)")
    fi
    RESULTS+=("$c $np $lt $rss $ce $pair $b")
  done; done
done

# Figures depend on the CPU (the batch kernel's vector width follows it): name it.
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) CPUs," \
  "$(grep -qw avx512f /proc/cpuinfo && echo AVX-512 || echo 'no AVX-512')"
$PY - "$NMEAS" "${RESULTS[@]}" <<'PYEOF'
import sys
nmeas = int(sys.argv[1])
rows = {}
seq = {}  # case -> [(threads, p-steps/s, ceiling)] in run order
for line in sys.argv[2:]:
    f = line.split()
    case, np, lt, natoms, rss_kb, ceil = f[0], int(f[1]), float(f[2]), int(f[3]), float(f[4]), float(f[5])
    pair_sum = float(f[6])  # p-steps/s of two 1-thread runs at once (0: not measured)
    kv = dict(x.split("=", 1) for x in f[8:] if "=" in x)
    r = dict(ceil=ceil, lig=natoms * nmeas / lt, lig_mem=rss_kb * 1024 / natoms,
             bs=float(kv["psps"]), bs_mem=float(kv["rss_mb"]) * 2**20 / float(kv["N"]),
             bs_heap=float(kv["mem_bytes_per_particle"]), N=natoms, runs=1,
             prof="force %s%% / neigh %s%% / integ %s%%" % (kv["pct_force"], kv["pct_neighbor"], kv["pct_integrate"]))
    seq.setdefault(case, []).append((np, r["bs"], ceil, pair_sum))
    best = rows.get((case, np))
    if best is None:
        rows[(case, np)] = r
        continue
    # Best of the repeats, each code and the ceiling on its own.
    best["runs"] += 1
    best["ceil"] = max(best["ceil"], r["ceil"])
    if r["lig"] > best["lig"]:
        best["lig"], best["lig_mem"] = r["lig"], r["lig_mem"]
    if r["bs"] > best["bs"]:
        for k in ("bs", "bs_mem", "bs_heap", "prof"):
            best[k] = r[k]
# Paired: the 1- and 2-thread runs of one repeat (about a minute apart) against the ceiling
# measured right after the 2-thread run; robust to the host's slow and fast phases, which a
# best-of-each mixes.
def median_range(values):
    e = sorted(values)
    med = e[len(e) // 2] if len(e) % 2 else 0.5 * (e[len(e) // 2 - 1] + e[len(e) // 2])
    return "%.0f%% (%.0f-%.0f%%)" % (100 * med, 100 * e[0], 100 * e[-1])
paired, pairs = {}, {}
for case, runs in seq.items():
    ones_twos = [(a, b) for a, b in zip(runs, runs[1:]) if a[0] == 1 and b[0] == 2]
    effs = [b2 / b1 / c2 for (_, b1, _, _), (_, b2, c2, _) in ones_twos]
    if effs:
        paired[case] = median_range(effs)
    # Two 1-thread runs at once against the 1-thread run of the repeat, and 2 threads against them.
    pr = [(s / b1, b2 / s) for (_, b1, _, _), (_, b2, _, s) in ones_twos if s > 0]
    if pr:
        pairs[case] = "%s / %s" % (median_range([x / 2 for x, _ in pr]), median_range([y for _, y in pr]))
print("\nceiling = 1->2 thread speed-up of an embarrassingly parallel loop, measured next to each run;")
print("every figure is the best of %d interleaved runs; 'paired' = median (range) over the repeats of"
      % max(r["runs"] for r in rows.values()))
print("(2-thread / 1-thread p-steps/s of one repeat) / (ceiling measured after that 2-thread run)")
if pairs:
    print("\n--pair: two 1-thread runs at once, per repeat: (their sum / 2) / (the 1-thread run), median")
    print("(range), i.e. the workload's own 1->2 ceiling as a share of 2; then the 2-thread run / their sum:")
    for case, text in sorted(pairs.items()):
        print("  %s: %s" % (case, text))
    print()
print("| case | N | thr | LIGGGHTS p-steps/s | blendsim p-steps/s | ratio | blendsim 1->2 | ceiling | of ceiling | paired | LIGGGHTS RSS B/p | blendsim RSS B/p (heap) | blendsim time split |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
for (case, np), r in sorted(rows.items()):
    sp = eff = ceil = pair = ""
    if np == 2 and (case, 1) in rows:
        s = r["bs"] / rows[(case, 1)]["bs"]
        sp, ceil, eff = "%.2f" % s, "%.2f" % r["ceil"], "%.0f%%" % (100 * s / r["ceil"])
        pair = paired.get(case, "")
    print("| %s | %d | %d | %.3g | %.3g | %.2f | %s | %s | %s | %s | %.0f | %.0f (%.0f) | %s |" % (
        case, r["N"], np, r["lig"], r["bs"], r["bs"] / r["lig"], sp, ceil, eff, pair, r["lig_mem"], r["bs_mem"],
        r["bs_heap"], r["prof"]))
PYEOF
