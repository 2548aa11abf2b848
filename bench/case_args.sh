# Sourced by bench/dem_vs_liggghts.sh and bench/dem_before_after.sh: the settled bed of a
# reference case of ../shared/bench/liggghts (a directory with case.json, mesh.stl and the
# LIGGGHTS dumps) and the arguments dem_case runs it with.
#
#   case_settle_steps DIR SETTLE_S   prints the number of steps that settle SETTLE_S seconds
#   case_dem_args DIR SETTLE_S       sets DEM_ARGS to dem_case's arguments for the settled bed:
#                                    mesh, dump, time step, skin (half the smallest radius),
#                                    rotation axis, period and phase (the settling time);
#                                    CASE_DUMP to the settled bed's dump
# Needs PY (a python3 with the json module).

case_json() { $PY -c "import json; c=json.load(open('$1/case.json')); print($2)"; }

case_settle_steps() {
  local dt
  dt=$(case_json "$1" "c['dt']")
  $PY -c "print(int(round($2/$dt)))"
}

case_dem_args() {
  local d=$1 dt nprep skin ox oy oz ax ay az period
  dt=$(case_json "$d" "c['dt']")
  nprep=$(case_settle_steps "$d" "$2")
  skin=$(case_json "$d" "0.5*min(c['radii'])")
  read -r ox oy oz ax ay az period < <(case_json "$d" "' '.join(map(str, c['origin'] + c['axis'] + [c['period']]))")
  CASE_DUMP=$d/prep_${nprep}.dump
  DEM_ARGS=(--mesh "$d/mesh.stl" --particles "$CASE_DUMP" --dt "$dt" --skin "$skin"
    --origin "$ox" "$oy" "$oz" --axis "$ax" "$ay" "$az" --period "$period"
    --phase-time "$($PY -c "print($nprep*$dt)")")
}
