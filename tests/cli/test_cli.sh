#!/usr/bin/env bash
# End-to-end tests of the orate command line: exit status, one-line errors, outputs.
#   test_cli.sh ORATE_BINARY DATA_DIR WORK_DIR SOURCE_DIR
set -uo pipefail
orate="$1"
data="$2"
work="$3"
source_dir="$4"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
# The built-in motion database is cached beside the work folder, not in the user's home.
export ORATE_CACHE_DIR="$work-cache"
source "$here/cli_checks.sh"

# --- help and version
expect_ok "version" "$orate" --version
grep -q "^orate [0-9]" out.log || bad "version output: $(cat out.log)"
for sub in tts align analyze; do expect_ok "help $sub" "$orate" "$sub" --help; done

# --- tts
expect_ok "tts" "$orate" tts --text "Hello, I have three ideas." -o hello.wav --timeline hello.json
[[ -s hello.wav && -s hello.json ]] || bad "tts outputs missing"
python3 - <<'PY' || bad "tts timeline JSON"
import json
t = json.load(open("hello.json"))
assert t["language"] == "en-us" and t["source"] == "tts"
assert [w["text"] for w in t["words"]] == ["Hello", "I", "have", "three", "ideas"], t["words"]
assert t["phonemes"][0]["start"] == 0 and abs(t["phonemes"][-1]["end"] - t["duration"]) < 0.01
assert len(t["phrases"]) == 2
PY
expect_ok "tts mandarin" "$orate" tts --text "你好，我有三个想法。" --lang cmn -o zh.wav --timeline zh.json
expect_ok "tts flite" "$orate" tts --engine flite --voice kal --text "Testing flite." -o flite.wav
expect_ok "tts list languages" "$orate" tts --list-languages
grep -qx "cmn" out.log || bad "cmn not listed"
printf 'Text from a file.\n' >in.txt
expect_ok "tts text file" "$orate" tts --text-file in.txt -o file.wav

expect_error "empty text" "text is empty" "$orate" tts --text "" -o x.wav
expect_error "whitespace text" "text is empty" "$orate" tts --text "   " -o x.wav
expect_error "punctuation only" "no words" "$orate" tts --text "?!..." -o x.wav
expect_error "emoji only" "no words" "$orate" tts --text "😀🎉" -o x.wav
printf 'bad \xff utf8' >bad.txt
expect_error "invalid utf8" "bad.txt: invalid UTF-8 at byte 4" "$orate" tts --text-file bad.txt -o x.wav
head -c 1048576 /dev/zero | tr '\0' 'a' | sed 's/a\{20\}/& /g' >big.txt
expect_error "1 MB of text" "limit" "$orate" tts --text-file big.txt -o x.wav
rm -f big.txt
expect_error "missing text file" "nope.txt: file not found" "$orate" tts --text-file nope.txt -o x.wav
expect_error "unknown language" "unknown language 'xx'" "$orate" tts --text hi --lang xx -o x.wav
expect_error "unknown voice" "unknown voice 'zz9'" "$orate" tts --text hi --voice zz9 -o x.wav
expect_error "unknown engine" "unknown TTS engine" "$orate" tts --text hi --engine nope -o x.wav
expect_error "bad output format" "unsupported output format '.mp3'" "$orate" tts --text hi -o x.mp3
expect_error "missing output folder" "does not exist" "$orate" tts --text hi -o nowhere/x.wav
expect_error "no output" "give an output" "$orate" tts --text hi
expect_error "unknown option" "see orate tts --help" "$orate" tts --text hi --bogus -o x.wav
expect_error "no subcommand" "error" "$orate"

# --- align
expect_ok "align" "$orate" align --audio hello.wav --text "Hello, I have three ideas." -o align.json
python3 -c "import json; t=json.load(open('align.json')); assert t['source']=='alignment' and len(t['words'])==5 and t['confidence']>0.5, t['confidence']" || bad "align JSON"
expect_ok "align mandarin dtw" "$orate" align --audio zh.wav --text "你好，我有三个想法。" -o zh_align.json
expect_error "align mismatch" "does not seem to match" "$orate" align --audio hello.wav --text "Seven silver spoons were stolen from my grandmother yesterday afternoon." -o m.json
expect_ok "align mismatch allowed" "$orate" align --allow-mismatch --audio hello.wav --text "Seven silver spoons were stolen yesterday." -o m.json
rm -f m.json
expect_error "align missing audio" "missing.wav" "$orate" align --audio missing.wav --text hi -o a.json
: >empty.wav
expect_error "align empty audio" "empty.wav" "$orate" align --audio empty.wav --text hi -o a.json
head -c 3000 /dev/urandom >noise.wav
expect_error "align corrupt audio" "noise.wav" "$orate" align --audio noise.wav --text hi -o a.json
head -c 20000 hello.wav >truncated.wav
expect_ok "align truncated audio" "$orate" align --allow-mismatch --audio truncated.wav --text "Hello" -o t.json
rm -f t.json
sox -n -r 16000 -c 1 silent.wav trim 0 1 2>/dev/null && \
  expect_error "align silent audio" "silent" "$orate" align --audio silent.wav --text hi -o a.json
expect_error "align no text" "text" "$orate" align --audio hello.wav -o a.json
expect_error "align acoustic mandarin" "English only" "$orate" align --method acoustic --audio zh.wav --text "你好" --lang cmn -o a.json

# --- analyze
expect_ok "analyze text" "$orate" analyze --text "Hello, I have three ideas." -o t.json -o t.wav
[[ -s t.json && -s t.wav ]] || bad "analyze outputs"
expect_ok "analyze audio+text" "$orate" analyze --audio hello.wav --text "Hello, I have three ideas." -o at.json
expect_ok "analyze audio only" "$orate" analyze --audio hello.wav -o ao.json
python3 -c "import json; t=json.load(open('ao.json')); assert t['source']=='recognition', t['source']; assert len(t['words'])>=3" || bad "analyze recognition"
expect_ok "analyze mandarin audio only" "$orate" analyze --audio zh.wav --lang cmn -o zo.json
python3 -c "import json; t=json.load(open('zo.json')); assert t['source']=='audio' and t['words']==[] and t['features']['frame_count']>0" || bad "analyze audio-only features"
expect_error "analyze nothing" "give --text" "$orate" analyze -o n.json
expect_error "analyze bad fps" "fps" "$orate" analyze --text hi --fps 0 -o n.json

# --- text analysis and markup
expect_ok "analyze tags" "$orate" analyze --text "Hello, I have three ideas. I am not happy." -o tags.json
python3 - <<'PY' || bad "analyze semantic/intentions JSON"
import json
t = json.load(open("tags.json"))
kinds = [s["kind"] for s in t["semantic"]]
assert kinds == ["greeting", "self", "three", "self"], kinds
three = t["semantic"][2]
assert three["word"] == "three" and three["start"] <= three["stroke"] < three["end"], three
assert [i["tag"] for i in t["intentions"]] == ["sadness"], t["intentions"]
assert all(i["tag"] != "happiness" for i in t["intentions"])
PY
expect_ok "markup" "$orate" tts --text "Look [gesture:left]there. [pause 600ms] <emphasis>Now</emphasis>!" -o mk.wav --timeline mk.json
python3 - <<'PY' || bad "markup JSON"
import json
t = json.load(open("mk.json"))
assert t["text"] == "Look there. Now!", t["text"]
assert [w["text"] for w in t["words"]] == ["Look", "there", "Now"]
assert t["semantic"][0]["kind"] == "left" and t["semantic"][0].get("forced"), t["semantic"]
p = t["pauses"][0]
assert abs(p["end"] - p["start"] - 0.6) < 0.01 and t["words"][2]["start"] >= p["end"], p
PY
expect_ok "no markup" "$orate" analyze --no-markup --text "Use [brackets] and *stars*." -o nm.json
expect_error "unknown markup" "unknown markup '\[wave\]' at byte 6" "$orate" analyze --text "Hello [wave] there" -o x.json
expect_error "unbalanced markup" "unbalanced '\*' at byte 6" "$orate" tts --text "Hello *there" -o x.wav
expect_error "markup only" "no words to speak once its markup is removed" "$orate" tts --text "[pause 400ms]" -o x.wav
expect_ok "mixed languages" "$orate" analyze --text "我很happy，let's go左边!" -o mixed.json

# Audio formats, rates and channel counts through sox
for spec in "flac:-r 16000" "ogg:-r 22050" "wav:-r 8000" "wav:-r 96000 -c 2"; do
  ext="${spec%%:*}"; opts="${spec#*:}"
  name="conv_${ext}_${opts// /}.${ext}"
  if sox hello.wav $opts "$name" 2>/dev/null; then
    expect_ok "analyze $name" "$orate" analyze --audio "$name" --text "Hello, I have three ideas." -o "conv.json"
  fi
done
if ffmpeg -loglevel error -y -i hello.wav conv.mp3 2>/dev/null; then
  expect_ok "analyze mp3" "$orate" analyze --audio conv.mp3 --text "Hello, I have three ideas." -o conv.json
fi
# Clipped audio still aligns
sox hello.wav clipped.wav gain 30 2>/dev/null && \
  expect_ok "analyze clipped" "$orate" analyze --audio clipped.wav --text "Hello, I have three ideas." --allow-mismatch -o conv.json

# The shared TTS sample, when the data is there
sample="$data/speech/tts-alignment-sample"
if [[ -f "$sample/tts.wav" ]]; then
  expect_ok "align shared sample" "$orate" align --audio "$sample/tts.wav" --text-file "$sample/tts.txt" -o sample.json
fi

# --- animate
expect_ok "animate" "$orate" animate --text "Bob bought a map." -o face.csv -o perf.json -o perf.wav
python3 - <<'PY' || bad "animate outputs"
import csv, json
rows = list(csv.reader(open("face.csv")))
header = rows[0]
assert header[:3] == ["Timecode", "BlendShapeCount", "EyeBlinkLeft"], header[:3]
jaw = header.index("JawOpen")
assert max(float(r[jaw]) for r in rows[1:]) > 0.2
p = json.load(open("perf.json"))
assert len(p["face"]["channels"]) == 52 and len(p["face"]["frames"]) == len(rows) - 1
PY
expect_ok "animate audio only" "$orate" animate --audio zh.wav --lang cmn -o zface.csv
# Without --motion-db the body comes from the built-in gesture library.
expect_ok "animate bvh from the built-in gestures" "$orate" animate --text "Hello, I have three ideas." -o builtin.bvh -o builtin.json
python3 - <<'PY' || bad "built-in gesture body"
import json
p = json.load(open("builtin.json"))
nodes = p["body"]["plan"]["nodes"]
assert nodes and all(n["source"].endswith(".bvh") for n in nodes), nodes[:2]
assert any(n.get("kind") in ("greeting", "self", "three") for n in nodes), [n.get("kind") for n in nodes]
PY
[[ -n "$(ls "$ORATE_CACHE_DIR")" ]] || bad "the built-in motion database was not cached"
expect_error "animate bvh without body" "--no-body leaves out" "$orate" animate --text hi --no-body -o body.bvh
expect_error "animate database and no body" "contradict" "$orate" animate --text hi --no-body --motion-db x.omdb -o f.csv
rm -f builtin.bvh builtin.json
expect_error "animate nothing" "give --text" "$orate" animate -o n.csv

# motion-db (body module): build from the Bandai dataset-2 takes (their own .json labels are not
# orate annotations and are skipped), inspect, and the one-line errors.
if [[ -d "$data/mocap/bandai/dataset-2" ]]; then
  expect_ok "motion-db build" "$orate" -q motion-db build "$data/mocap/bandai/dataset-2" -o gestures.omdb
  expect_ok "motion-db info" "$orate" motion-db info gestures.omdb
  grep -q "^nodes: " out.log && ok || bad "motion-db info: no nodes line"
  rm -f gestures.omdb
  expect_ok "motion-db build annotated" "$orate" -q motion-db build "$data/mocap/bandai/dataset-2" \
    --annotations "$source_dir/tests/data/motion-db/bandai.annotations.json" --connect -o gestures.omdb
  expect_ok "animate body" "$orate" animate --motion-db gestures.omdb --seed 3 -o body.bvh -o body.json -o body.wav \
    --text "Hello everyone! We have waited for this meeting for a very long time, and there is a lot to talk about. So now, please put your hands up."
  python3 - <<'PY' || bad "animate body outputs"
import json
p = json.load(open("body.json"))
b = p["body"]
lines = open("body.bvh").read().splitlines()
frames = int(next(l for l in lines if l.startswith("Frames:")).split()[1])
assert frames == b["frame_count"] == len(p["face"]["frames"]), (frames, b["frame_count"])
nodes = b["plan"]["nodes"]
first_word = p["words"][0]["start"]  # after the 0.5 s lead-in; the first node may begin up to 0.5 s before it
assert first_word - 0.54 <= nodes[0]["start"] <= first_word and abs(nodes[-1]["end"] - p["duration"]) < 1e-3, nodes
assert all(a["end"] == b2["start"] for a, b2 in zip(nodes, nodes[1:]))
performed = {n["semantic_kind"] for n in nodes if n.get("kind") == n.get("semantic_kind")}
assert performed == {"greeting", "up"}, nodes
strokes = {s["kind"]: s["stroke"] for s in p["semantic"]}
assert all(abs(n["stroke"] - strokes[n["kind"]]) < 0.3 for n in nodes if n["kind"] in performed), nodes
PY
  # The avatar with the face and the retargeted body as one animation, valid glTF.
  avatar_glb="$data/avatars/brunette-t.glb"
  if [[ -f "$avatar_glb" ]]; then
    expect_ok "animate avatar glb" "$orate" animate --motion-db gestures.omdb --seed 3 --avatar "$avatar_glb" \
      -o body.glb --text "Hello everyone! Please put your hands up."
    expect_ok "animated glb validates" node "$source_dir/tools/gltf_validate.js" body.glb
    grep -q ": 0 errors" out.log && ok || bad "gltf validator: $(cat out.log)"
    expect_ok "animated glb loads" "$orate" avatar info body.glb
    python3 - <<'PY' || bad "animated glb contents"
import json, struct
b = open("body.glb", "rb").read()
j = json.loads(b[20:20 + struct.unpack("<I", b[12:16])[0]])
a = j["animations"][-1]
paths = [c["target"]["path"] for c in a["channels"]]
assert paths.count("weights") >= 1 and paths.count("rotation") >= 20 and paths.count("translation") == 1, paths
nodes = {j["nodes"][c["target"]["node"]]["name"] for c in a["channels"] if c["target"]["path"] == "rotation"}
assert {"Hips", "Head", "LeftForeArm", "RightHand"} <= nodes, nodes
PY
    expect_ok "animate avatar face only" "$orate" animate --avatar "$avatar_glb" -o face.glb --text "Hi there."
    expect_ok "face glb validates" node "$source_dir/tools/gltf_validate.js" face.glb
    expect_ok "animate glb on the built-in avatar" "$orate" animate --text "Hi there." -o builtin.glb
    expect_ok "built-in avatar's animated glb validates" node "$source_dir/tools/gltf_validate.js" builtin.glb
    grep -q ": 0 errors" out.log && ok || bad "gltf validator: $(cat out.log)"
    rm -f builtin.glb
    echo "not an avatar" > fake.glb
    expect_error "animate glb bad avatar" "fake.glb" "$orate" animate --text hi --avatar fake.glb -o x.glb
    rm -f fake.glb
    rm -f body.glb face.glb
  fi
  expect_error "animate missing database" "absent.omdb" "$orate" animate --text hi --motion-db absent.omdb -o b.bvh
  expect_ok "animate body other seed" "$orate" animate --motion-db gestures.omdb --seed 4 -o other.bvh \
    --text "Hello everyone! We have waited for this meeting for a very long time, and there is a lot to talk about. So now, please put your hands up."
  expect_ok "eval body" "$orate" eval body body.bvh --audio body.wav --performance body.json --other other.bvh -o report.json
  for line in "strokes (strength maxima)" "foot skating" "transition roughness" "semantic coverage: 1.00" "diversity" \
      "turning, forearm: max" "turning, hand: max" "start: " "end: " "kinds: "; do
    grep -q "$line" out.log && ok || bad "eval body: no '$line' in $(cat out.log)"
  done
  python3 -c "import json; r = json.load(open('report.json')); assert r['semantic_coverage']['tags'] == 2, r; \
assert set(r['turning']['groups']) >= {'upper_arm', 'forearm', 'hand'}, r; \
assert abs(sum(k['share'] for k in r['kinds']) - 1) < 0.01, r; assert 'starts_at_rest' in r['rest'], r" \
    || bad "eval body JSON"
  expect_ok "animate face only" "$orate" animate --text hi --no-body -o faceonly.json
  expect_error "eval body without plan" "no \"body\" object" "$orate" eval body body.bvh --audio body.wav --performance faceonly.json
  expect_error "eval body wrong audio" "the motion lasts" "$orate" eval body body.bvh --audio hello.wav
  echo "HIERARCHY" > fake.bvh
  expect_error "eval body bad bvh" "fake.bvh" "$orate" eval body fake.bvh --audio body.wav
  rm -f gestures.omdb body.bvh body.json body.wav other.bvh report.json fake.bvh
fi
mkdir -p no_bvh
expect_error "motion-db empty dir" "no .bvh files" "$orate" motion-db build no_bvh -o e.omdb
expect_error "motion-db missing dir" "no such directory" "$orate" motion-db build absent_dir -o e.omdb
echo "not a database" > fake.omdb
expect_error "motion-db info foreign" "not an orate motion database" "$orate" motion-db info fake.omdb
rm -rf no_bvh fake.omdb

# --- gestures: an authored library realised as takes, then a motion database built from them
cat >lib.json <<'JSON'
{"format": "orate-gestures", "version": 1, "gestures": [
  {"name": "stop_palm", "kind": "stop", "phases": [
    {"phase": "preparation", "seconds": 0.3, "right": {"wrist": "chest near near", "palm": "forward", "shape": "open"}},
    {"phase": "stroke", "seconds": 0.2, "overshoot": 0.15, "right": {"wrist": "chest near far", "palm": "forward", "shape": "open"}},
    {"phase": "hold", "seconds": 0.3}, {"phase": "retraction", "seconds": 0.4}]},
  {"name": "no_shake", "kind": "no", "phases": [{"phase": "stroke", "seconds": 0.8, "head": {"move": "shake", "degrees": 15}}]}]}
JSON
expect_ok "gestures realise" "$orate" gestures realise lib.json -o takes --variants 3 --seed 2
grep -q "^2 gestures, 6 takes in takes" out.log || bad "gestures realise summary: $(cat out.log)"
[[ -s takes/stop_palm_3.bvh && -s takes/no_shake_1.json ]] || bad "gestures realise: takes missing"
expect_ok "motion-db from gestures" "$orate" -q motion-db build takes --connect -o takes.omdb
expect_ok "motion-db info gestures" "$orate" motion-db info takes.omdb
grep -q "kinds (2 of 24):" out.log || bad "gesture database kinds: $(grep kinds out.log)"
# The same takes on a rig no table knows: refused without a bone map, built and evaluated with one.
mkdir -p odd_rig
for f in takes/*.bvh; do
  sed -E 's/ROOT Hips[[:space:]]*$/ROOT Pelvis_X/; s/JOINT (Left|Right)(Arm|ForeArm|Hand|UpLeg|Leg|Foot)[[:space:]]*$/JOINT \1_\2_x/' \
    "$f" >"odd_rig/$(basename "$f")"
done
cp takes/*.json odd_rig/
expect_error "motion-db unknown rig" "not a humanoid skeleton the bone map knows" \
  "$orate" motion-db build odd_rig -o odd.omdb
python3 - <<'PY'
import json
m = {"hips": "Pelvis_X"}
for side, s in (("left", "Left"), ("right", "Right")):
    for bone, joint in (("UpperArm", "Arm"), ("LowerArm", "ForeArm"), ("Hand", "Hand"),
                        ("UpperLeg", "UpLeg"), ("LowerLeg", "Leg"), ("Foot", "Foot")):
        m[side + bone] = f"{s}_{joint}_x"
json.dump(m, open("odd_map.json", "w"))
json.dump({"hips": "Pelvis_X", "leftElbow": "Left_ForeArm_x"}, open("bad_bone.json", "w"))
json.dump({"hips": "Pelvis_Y"}, open("bad_joint.json", "w"))
PY
expect_ok "motion-db bone map" "$orate" -q motion-db build odd_rig --bone-map odd_map.json --connect -o odd.omdb
expect_ok "animate odd rig" "$orate" animate --motion-db odd.omdb --text "Stop, please. Stop right there and wait." -o odd.bvh -o odd.wav
grep -q "JOINT Left_Hand_x" odd.bvh || bad "animate odd rig: the output is not on the database's rig"
expect_ok "eval body bone map" "$orate" eval body odd.bvh --audio odd.wav --bone-map odd_map.json
grep -q "turning, hand" out.log || bad "eval body bone map: no turning figures"
expect_error "eval body odd rig unmapped" "odd.bvh: not a humanoid skeleton" "$orate" eval body odd.bvh --audio odd.wav
expect_error "bone map unknown bone" "bad_bone.json: 'leftElbow' is not a humanoid bone name" \
  "$orate" motion-db build odd_rig --bone-map bad_bone.json -o odd2.omdb
expect_error "bone map does not fit" "bad_joint.json maps 'hips' to joint 'Pelvis_Y', which the skeleton does not have" \
  "$orate" motion-db build odd_rig --bone-map bad_joint.json -o odd2.omdb
expect_error "bone map missing" "absent_map.json: cannot read the bone map" \
  "$orate" eval body odd.bvh --audio odd.wav --bone-map absent_map.json
[[ ! -e odd2.omdb ]] || bad "bone map errors left a database behind"
rm -rf odd_rig odd.omdb odd.bvh odd.wav odd_map.json bad_bone.json bad_joint.json
sed 's/"chest near far"/"chest near yonder"/' lib.json >bad_lib.json
expect_error "gestures bad depth" "bad_lib.json: gesture 'stop_palm': phase 1: right: unknown depth 'yonder'" \
  "$orate" gestures realise bad_lib.json -o bad_takes
[[ ! -e bad_takes ]] || bad "gestures bad depth: bad_takes was made"
expect_error "gestures missing library" "nope.json" "$orate" gestures realise nope.json -o t
rm -rf lib.json bad_lib.json takes takes.omdb

echo "cli: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
