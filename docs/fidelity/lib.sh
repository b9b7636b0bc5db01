# Shared by the fidelity scripts: the gepbot binary and one run file made at most once.
B=${GEPBOT:-target/release/gepbot}
# Empty: the shipped recombination pairing (random-partner); PAIRING=in-order measures under
# the pairing of the tables before 2026-12-18.
PAIRING=${PAIRING:-}
# A full study (gepbot study --out "$STUDY"): the arms under the shipped readings are its run
# files, so that docs/FIDELITY.md and the study's REPORT.md come from the same files.
STUDY=${STUDY:-runs/study}

# pairing_flags: the --set of PAIRING, nothing for the shipped pairing.
pairing_flags() {
  [[ -n $PAIRING ]] && printf '%s\n' --set "evolution.pairing=$PAIRING"
  return 0
}

# from_study FILE NAME: FILE becomes a link to the study's run set NAME when the study has it
# and the shipped pairing is measured; false otherwise (the caller then evolves FILE itself).
from_study() {
  local f=$1 s=$STUDY/runs/$2.mcap
  [[ -z $PAIRING && -s $s && ! -L $s ]] || return 1
  [[ -e $f ]] && return 0
  ln -s "$(realpath "$s")" "$f"
}

# evolve_once FILE CONFIG [evolve flags...]: runs CONFIG into FILE unless FILE exists. gepbot
# writes FILE only when its runs are complete (meanwhile X.partial.mcap), and a partial file of
# a stopped script is resumed, so a stopped script continues cleanly.
evolve_once() {
  local f=$1 config=configs/$2.toml
  shift 2
  [[ -s $f ]] && return 0
  local pairing
  mapfile -t pairing < <(pairing_flags)
  local part=${f%.mcap}.partial.mcap
  if [[ -s $part ]]; then
    "$B" evolve --config "$config" --resume "$part" --out "$f" --quiet \
      "${pairing[@]}" "$@"
  else
    "$B" evolve --config "$config" --out "$f" --quiet "${pairing[@]}" "$@"
  fi
}

# The --set of a selection name: roulette, roulette-clipped, or tournament (5% of the population).
selection_set() {
  case $1 in
    tournament) echo 'evolution.selection={ tournament = { fraction = 0.05 } }' ;;
    *) echo "evolution.selection=$1" ;;
  esac
}

# The chapter-3 configs run at their own sizes (the oa-ug head sweep aside).
CHAPTER3=(adapt-similar adapt-complex sensor-vel-actions sensor-vel-sensor multi-out-dd
  sensor-vel-actions-adapt sensor-vel-sensor-adapt multi-out-dd-adapt multi-out-ug-adapt
  multi-out-sensor-adapt)
