#!/usr/bin/env bash
# End-to-end tests of the face commands: animate's lip and upper-face model choice, eval face,
# train face and train upper-face.
#   test_face_cli.sh ORATE_BINARY DATA_DIR WORK_DIR SOURCE_DIR
set -uo pipefail
orate="$1"
work="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
# The built-in motion database is cached beside the work folder, not in the user's home.
export ORATE_CACHE_DIR="$work-cache"
source "$here/cli_checks.sh"

text="Bob bought a big map, maybe more pumps."
expect_ok "animate learned" "$orate" animate --text "$text" --lip-model learned -o learned.csv -o learned.json
expect_ok "animate coarticulation" "$orate" animate --text "$text" --lip-model coarticulation -o coart.json
expect_ok "analyze timeline" "$orate" analyze --text "$text" -o timeline.json
expect_ok "eval face" "$orate" eval face --pred learned.csv --truth coart.json --alignment timeline.json -o report.json
grep -q "| jawOpen |" out.log || bad "eval face: no jawOpen row: $(head -c 300 out.log)"
grep -q "bilabial closure (pred)" out.log || bad "eval face: no closure line"
python3 - <<'PY' || bad "eval face report JSON"
import json
r = json.load(open("report.json"))
assert -1 <= r["mean_pearson_r"] <= 1 and r["mean_mse"] >= 0, r
assert len(r["channels"]) == 14, r["channels"].keys()
assert r["bilabial_closure_pred"]["total"] >= 8 and r["bilabial_closure_pred"]["rate"] >= 0.95, r
PY
expect_ok "eval face self" "$orate" eval face --pred coart.json --truth coart.json -o self.json
python3 -c "import json; r=json.load(open('self.json')); assert r['lag_ms']==0 and r['mean_mse']==0, r" \
  || bad "eval face against itself"

expect_error "eval face missing" "nothing.csv" "$orate" eval face --pred nothing.csv --truth coart.json
expect_error "eval face channel" "'mouthWide' is not an ARKit blend shape" \
  "$orate" eval face --pred coart.json --truth coart.json --channels jawOpen,mouthWide
printf '{"face": {"fps": 30, "channels": ["jawOpen"], "frames": [[0.1], [0.2, 0.3]]}}' >bad.json
expect_error "eval face ragged" "face.frames\[1\] has 2 values" "$orate" eval face --pred bad.json --truth coart.json
expect_error "eval face format" "unsupported face track format" "$orate" eval face --pred timeline.txt --truth coart.json
head -c 100 learned.csv >notweights.olip
expect_error "animate foreign weights" "not an orate lip model" \
  "$orate" animate --text "$text" --lip-weights notweights.olip -o x.csv
expect_error "animate lip model name" "lip-model" "$orate" animate --text "$text" --lip-model neural -o x.csv
expect_error "animate missing ORATE_LIP_MODEL" "ORATE_LIP_MODEL: nowhere.olip does not exist" \
  env ORATE_LIP_MODEL=nowhere.olip "$orate" animate --text "$text" --lip-model learned -o x.csv
# The built-in weights are compiled in: the binary finds them from any folder.
(cd / && "$orate" animate --text "Bob." --lip-model learned -o "$OLDPWD/builtin.csv" 2>/dev/null) \
  && [[ -s builtin.csv ]] && ok || bad "animate with the built-in lip model from another folder"
rm -f bad.json notweights.olip

# The learned upper face instead of the prosody one (assets/models/upper_face.oupf).
upper_weights="$4/assets/models/upper_face.oupf"
if [[ -f "$upper_weights" ]]; then
  expect_ok "animate learned upper face" "$orate" animate --text "$text" --seed 2 \
    --upper-face-model "$upper_weights" -o upper.json
  expect_ok "animate prosody upper face" "$orate" animate --text "$text" --seed 2 -o prosody.json
  python3 - <<'PY' || bad "animate --upper-face-model: the upper face is not the learned one"
import json
a, b = json.load(open("upper.json"))["face"], json.load(open("prosody.json"))["face"]
i = a["channels"].index("browInnerUp")
ua, ub = [f[i] for f in a["frames"]], [f[i] for f in b["frames"]]
assert len(ua) == len(ub) and ua != ub, "same brows"
assert all(0 <= v <= 1 for f in a["frames"] for v in f)
PY
  rm -f upper.json prosody.json
fi
head -c 100 learned.csv >notupper.oupf
expect_error "animate foreign upper-face weights" "notupper.oupf: not an orate upper-face model" \
  "$orate" animate --text "$text" --upper-face-model notupper.oupf -o x.csv
rm -f notupper.oupf
expect_error "animate missing upper-face weights" "nowhere.oupf" \
  "$orate" animate --text "$text" --upper-face-model nowhere.oupf -o x.csv

# train face: a tiny run when the trainer is built (it needs libtorch).
if [[ -x "$(dirname "$orate")/orate-train" ]]; then
  expect_ok "train face" "$orate" train face --synthetic --synthetic-sentences 2 --steps 20 \
    --eval-every 10 -o tiny.olip --report tiny.json
  expect_ok "animate tiny" "$orate" animate --text "$text" --lip-weights tiny.olip -o tiny.csv
  expect_error "train face nothing" "no training data" "$orate" train face -o none.olip
  # Usage errors are one line too, with where the options are.
  expect_error "train face stray argument" "not expected: stray (see orate train face --help)" \
    "$orate" train face stray -o none.olip
  expect_error "train face negative seed" "'-3' is not a whole number" "$orate" train face --seed -3 -o none.olip
  expect_error "train face holdout" "--holdout 'x' is not among" \
    "$orate" train face --synthetic --synthetic-sentences 2 --holdout x -o none.olip
  expect_ok "train upper-face" "$orate" train upper-face --synthetic-sentences 4 --steps 20 \
    --eval-every 10 -o tiny.oupf --report tiny-upper.json
  expect_ok "animate tiny upper face" "$orate" animate --text "$text" --upper-face-model tiny.oupf \
    -o tiny-upper.csv
  expect_error "train upper-face holdout" "--holdout-group '042' is not among" \
    "$orate" train upper-face --synthetic-sentences 4 --holdout-group 042 -o none.oupf
fi

echo "face cli: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
