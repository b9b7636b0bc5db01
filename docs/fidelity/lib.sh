# Shared by the fidelity scripts: the gepbot binary and one run file made at most once.
B=${GEPBOT:-target/release/gepbot}

# evolve_once FILE CONFIG [evolve flags...]: runs CONFIG into FILE unless FILE exists; the file
# appears only when its runs are complete, so a stopped script resumes cleanly.
evolve_once() {
  local f=$1 config=configs/$2.toml
  shift 2
  [[ -s $f ]] && return 0
  "$B" evolve --config "$config" --out "$f.part" --quiet "$@" && mv "$f.part" "$f"
}
