#!/usr/bin/env bash
# The continuous part of the study at full size (each config's own runs and sizes) under the
# shipped readings, and under the earlier readings where docs/FIDELITY.md compares them.
# Usage: docs/fidelity/continuous.sh [OUT] [PART...]   PART: wall chapter3 forage lerg (all),
#   wall-readings (wall following within 0.5 m and from the robot's edge),
#   lerg-half (le-rg-cont in wall2 with points within 0.5 m), lerg-cells (wall2 under the earlier
#   cell points)
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
OUT=${1:-runs/fidelity/continuous}
shift || true
PARTS=${*:-wall chapter3 forage lerg}
mkdir -p "$OUT"
run() { # name config [evolve flags...]
  local name=$1
  shift
  evolve_once "$OUT/$name.mcap" "$@"
}
shipped() { # name study-run-set config [evolve flags...]: the study's run set when it has it
  local name=$1 set=$2
  shift 2
  from_study "$OUT/$name.mcap" "$set" || evolve_once "$OUT/$name.mcap" "$@"
}
for part in $PARTS; do
  case $part in
  wall)
    for room in wall2 wall3 wall4 wall5; do
      for alg in ug mg; do
        shipped "wall-$alg-$room" "wall-cont-$alg-$room" "wall-cont-$alg" --world "$room"
      done
    done
    for alg in ug mg; do run "wall-cells-$alg-wall2" "wall-cont-$alg" --set task.points=cells; done
    ;;
  wall-readings)
    # the study's other wording of eq. 4.2 ("less than 0.5 metres away") and the distance
    # measured from the robot's edge: does ugGEP fall toward the study's 40%?
    for room in wall2 wall3 wall4 wall5; do
      for alg in ug mg; do
        run "wall-half-$alg-$room" "wall-cont-$alg" --world "$room" --set task.distance=0.5
        run "wall-edge-$alg-$room" "wall-cont-$alg" --world "$room" --set task.measured_from=edge
      done
    done
    ;;
  chapter3)
    for h in 2 3 4 5 6 7 8 9 10; do shipped "oa-ug-h$h" "oa-ug-h$h" oa-ug --head "$h"; done
    for c in "${CHAPTER3[@]}"; do
      shipped "$c" "$c" "$c"
    done
    # Simbad's DifferentialKinematic uses the robot's radius as the half wheel base
    run wheel-base-0.3-multi-out-dd multi-out-dd --set robot.wheel_base=0.3
    run wheel-base-0.3-multi-out-dd-adapt multi-out-dd-adapt --set robot.wheel_base=0.3
    # the earlier readings: cells, no stagnation rule, sensor-velocity turns keep the speed
    old="--set task.coordinates=cells --set task.stagnation=none"
    # shellcheck disable=SC2086
    run old-multi-out-dd multi-out-dd $old
    # shellcheck disable=SC2086
    run old-sensor-vel-actions sensor-vel-actions $old
    # shellcheck disable=SC2086
    run old-sensor-vel-sensor sensor-vel-sensor $old --set control.turn=keeps-speed
    ;;
  forage)
    for c in ug oa energy cascaded; do
      shipped "forage-$c" "forage-$c" "forage-$c"
      run "forage-cells-$c" "forage-$c" --set task.coordinates=cells
    done
    ;;
  lerg)
    for room in wall2 wall3 wall4 wall5; do
      for alg in mg le rg mgl; do
        shipped "lerg-$alg-$room" "le-rg-cont-$alg-$room" "le-rg-cont-$alg" --world "$room"
      done
    done
    shipped lerg-le-ifand-wall2 le-rg-cont-le-ifand-wall2 le-rg-cont-le-ifand
    ;;
  lerg-cells)
    # the earlier reading of eq. 4.2 (a point per wall-adjacent 1 m cell entered: a lap per start)
    for alg in mg le rg mgl; do run "lerg-cells-$alg-wall2" "le-rg-cont-$alg" --set task.points=cells; done
    ;;
  lerg-half)
    # the study's other wording, "less than 0.5 metres away", in wall2
    for alg in mg le rg mgl; do run "lerg-half-$alg-wall2" "le-rg-cont-$alg" --set task.distance=0.5; done
    run lerg-half-le-ifand-wall2 le-rg-cont-le-ifand --set task.distance=0.5
    ;;
  *) echo "unknown part $part: wall, wall-readings, chapter3, forage, lerg, lerg-half or lerg-cells" >&2; exit 2 ;;
  esac
done
