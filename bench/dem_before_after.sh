#!/usr/bin/env bash
# Two builds of dem_case compared run by run on beds that bench/dem_vs_liggghts.sh settled: for
# each case and thread count, ROUNDS pairs of runs in alternating order (before, after; after,
# before; ...), with that script's arguments. A shared host's speed drifts between phases by
# more than a change of a few per cent; runs a few seconds apart see the same phase.
#
# usage: bench/dem_before_after.sh --work DIR --before DEM_CASE --after DEM_CASE [--bits]
#                                  [--rounds N] [--steps N] [--warm N] [--settle SECONDS] CASE...
#   DIR: the --work directory of a bench/dem_vs_liggghts.sh run that settled CASE...
# Prints one line per run, then per (case, threads) the runs and the ratio of the medians.
#   --bits: instead, one run of each build per (case, threads), 1000 steps from the dump (or
#     --steps), compared by kinetic energy to 17 digits, contact and rebuild counts; exits 1
#     when they differ.
set -euo pipefail
WORK="" BEFORE="" AFTER="" ROUNDS=3 NMEAS=1500 NWARM=300 SETTLE_S=0.15 BITS=0 STEPS_SET=0 CASES=()
while (($#)); do
  case $1 in
    --work) WORK=$2; shift ;;
    --before) BEFORE=$2; shift ;;
    --after) AFTER=$2; shift ;;
    --rounds) ROUNDS=$2; shift ;;
    --steps) NMEAS=$2; STEPS_SET=1; shift ;;
    --bits) BITS=1 ;;
    --warm) NWARM=$2; shift ;;
    --settle) SETTLE_S=$2; shift ;;
    -h|--help) sed -n 2,13p "$0"; exit 0 ;;
    *) CASES+=("$1") ;;
  esac
  shift
done
[[ -n $WORK && -x $BEFORE && -x $AFTER && ${#CASES[@]} -gt 0 ]] || { sed -n 7,13p "$0"; exit 2; }
if ((BITS)); then
  ROUNDS=1 NWARM=0
  ((STEPS_SET)) || NMEAS=1000
fi
PY=/usr/bin/python3
source "$(dirname "$0")/case_args.sh"
LINES=()
DIFFER=0
for c in "${CASES[@]}"; do
  d=$WORK/cases/$c
  [[ -f $d/case.json ]] || { echo "$d/case.json: settle $c with bench/dem_vs_liggghts.sh first"; exit 1; }
  case_dem_args "$d" "$SETTLE_S"
  [[ -f $CASE_DUMP ]] || { echo "$CASE_DUMP missing (another --settle?)"; exit 1; }
  for t in 1 2; do
    for ((r = 1; r <= ROUNDS; r++)); do
      order="before after"
      ((r % 2 == 0)) && order="after before"
      declare -A state=()
      for b in $order; do
        bin=$BEFORE
        [[ $b == after ]] && bin=$AFTER
        sleep 1
        out=$("$bin" "${DEM_ARGS[@]}" --threads $t --warm "$NWARM" --steps "$NMEAS" 2>/dev/null) ||
          { echo "$c threads=$t: $b's dem_case failed"; exit 1; }
        if ((BITS)); then
          state[$b]=$(echo "$out" | grep -o 'rebuilds=[0-9]*\|pair_contacts=[0-9]*\|wall_contacts=[0-9]*\|ke=[0-9.e+-]*' | paste -sd' ')
          echo "$c threads=$t $b ${state[$b]}"
          continue
        fi
        psps=$(echo "$out" | sed -n 's/.* psps=\([0-9.e+]*\).*/\1/p' | head -1)
        echo "$c threads=$t round=$r $b psps=$psps"
        LINES+=("$c $t $b $psps")
      done
      if ((BITS)); then
        if [[ -n ${state[before]} && ${state[before]} == "${state[after]}" ]]; then
          echo "$c threads=$t: same"
        else
          echo "$c threads=$t: DIFFER"
          DIFFER=1
        fi
      fi
      unset state
    done
  done
done
((BITS)) && exit $DIFFER
$PY - "${LINES[@]}" <<'PYEOF'
import statistics, sys
runs = {}
for line in sys.argv[1:]:
    case, threads, which, psps = line.split()
    runs.setdefault((case, int(threads)), {}).setdefault(which, []).append(float(psps) / 1e6)
print("\n| case | threads | before, M p-steps/s | after | after / before, medians |")
print("| --- | --- | --- | --- | --- |")
for (case, threads), r in runs.items():
    print("| %s | %d | %s | %s | %.3f |" % (case, threads, ", ".join("%.2f" % x for x in r["before"]),
          ", ".join("%.2f" % x for x in r["after"]),
          statistics.median(r["after"]) / statistics.median(r["before"])))
PYEOF
