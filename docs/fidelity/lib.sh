# Shared by the fidelity scripts: the gepbot binary and one run file made at most once.
B=${GEPBOT:-target/release/gepbot}
# The tables of docs/FIDELITY.md were measured before recombination paired the odd one out
# with a random partner; PAIRING=random-partner measures under today's default.
PAIRING=${PAIRING:-in-order}

# evolve_once FILE CONFIG [evolve flags...]: runs CONFIG into FILE unless FILE exists. gepbot
# writes FILE only when its runs are complete (meanwhile X.partial.mcap), and a partial file of
# a stopped script is resumed, so a stopped script continues cleanly.
evolve_once() {
  local f=$1 config=configs/$2.toml
  shift 2
  [[ -s $f ]] && return 0
  local part=${f%.mcap}.partial.mcap
  if [[ -s $part ]]; then
    "$B" evolve --config "$config" --resume "$part" --out "$f" --quiet \
      --set "evolution.pairing=$PAIRING" "$@"
  else
    "$B" evolve --config "$config" --out "$f" --quiet --set "evolution.pairing=$PAIRING" "$@"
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
