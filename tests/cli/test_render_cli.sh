#!/usr/bin/env bash
# End-to-end tests of orate render / say: the MP4 (streams, size, duration against the speech),
# PNG frames and a still, and one-line errors that leave nothing behind for bad avatars, options
# and outputs, including a full disk.
#   test_render_cli.sh ORATE_BINARY DATA_DIR WORK_DIR SOURCE_DIR
set -uo pipefail
orate="$1"
data="$2"
work="$3"
source_dir="$4"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
# The built-in motion database and avatar are cached beside the work folder, not in the user's
# home, and made afresh each run.
export ORATE_CACHE_DIR="$work-cache"
rm -rf "$ORATE_CACHE_DIR"
source "$here/cli_checks.sh"

finish() {
  echo "render cli: $passed passed, $failed failed"
  [[ $failed -eq 0 ]]
  exit $?
}

avatar="$data/avatars/brunette-t.glb"
small=(--width 320 --height 180)

# --- the built-in avatar: made on first use (into the cache), valid glTF, a blendshape sheet
expect_ok "say on the built-in avatar" "$orate" -q say "Hello, I have three ideas." "${small[@]}" \
  -o builtin.mp4 -o builtin.png --sheet words.png
cached_avatar=$(ls "$ORATE_CACHE_DIR"/default-avatar-*.glb 2>/dev/null)
[[ -f "$cached_avatar" ]] && ok || bad "built-in avatar not cached: $(ls "$ORATE_CACHE_DIR")"
ffprobe -v error -show_entries stream=codec_type,width,height -of csv=p=0 builtin.mp4 >probe.txt 2>&1
grep -q "video,320,180" probe.txt && grep -q "^audio" probe.txt && ok || bad "builtin.mp4: $(cat probe.txt)"
python3 - <<'PY' || bad "builtin.png is not a 320x180 PNG"
import struct
b = open("builtin.png", "rb").read(24)
assert b[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", b[16:24]) == (320, 180)
PY
expect_ok "avatar generate" "$orate" avatar generate -o default.glb
cmp -s default.glb "$cached_avatar" && ok || bad "generated avatar differs from the cached one"
expect_ok "built-in avatar validates" node "$source_dir/tools/gltf_validate.js" default.glb
grep -q ": 0 errors" out.log && ok || bad "gltf validator: $(cat out.log)"
expect_ok "built-in avatar info" "$orate" avatar info default.glb
grep -q "ARKit-52: 52 of 52 present" out.log && grep -q "52 of 52 bones" out.log && ok || bad "avatar info: $(cat out.log)"
expect_ok "avatar sheet" "$orate" avatar sheet -o sheet.png --tile 64 --columns 53
python3 - <<'PY' || bad "sheet size"
import struct
b = open("sheet.png", "rb").read()
w, h = struct.unpack(">II", b[16:24])
assert (w, h) == (53 * 64, 64 + 22), (w, h)
PY
# The word sheet: one 480x270 tile a timed semantic word (Hello, I, three), labelled.
python3 - <<'PY' || bad "words.png is not 3 tiles of 480x270"
import struct
b = open("words.png", "rb").read(24)
assert struct.unpack(">II", b[16:24]) == (3 * 480, 270 + 22), struct.unpack(">II", b[16:24])
PY
expect_error "sheet not a png" "x.jpg" "$orate" say "Hi." -o x.wav --sheet x.jpg
expect_error "sheet without semantic words" "no semantic words" "$orate" say "Mm." "${small[@]}" \
  --camera face --no-body -o x.wav --sheet x.png
[[ ! -e x.png ]] && ok || bad "sheet without semantic words left x.png"
expect_error "avatar generate to a txt" "x.txt" "$orate" avatar generate -o x.txt
expect_error "avatar generate into no folder" "missing/x.glb" "$orate" avatar generate -o missing/x.glb
[[ ! -e missing ]] && ok || bad "avatar generate left missing/"
expect_error "avatar sheet tile size" "tile size 10" "$orate" avatar sheet --tile 10 -o s.png
expect_error "avatar sheet camera" "unknown camera 'side'" "$orate" avatar sheet --camera side -o s.png
[[ ! -e s.png ]] && ok || bad "avatar sheet left s.png"

# --- orate gestures sheet: 24 tiles (6 a row) of each kind's key frame, every gesture read
expect_ok "gestures sheet" "$orate" gestures sheet --width 160 --height 90 -o gestures.png
python3 - <<'PY' || bad "gestures.png is not 6 x 4 tiles of 160x90"
import struct
b = open("gestures.png", "rb").read(24)
w, h = struct.unpack(">II", b[16:24])
assert w == 6 * 160 and h >= 4 * 90, (w, h)
PY
grep -q "^you  *you_point  *forearm" out.log && grep -Eq "^[0-9]+ of 96 gestures read from the upper camera" out.log \
  && ok || bad "gestures sheet report: $(tail -2 out.log)"
rm -f gestures.png
expect_error "gestures sheet face camera" "unknown camera 'face'" "$orate" gestures sheet --camera face -o g.png
expect_error "gestures sheet not png" "g.jpg" "$orate" gestures sheet -o g.jpg
expect_error "gestures sheet missing library" "nope.json" "$orate" gestures sheet nope.json -o g.png
expect_error "gestures sheet missing avatar" "nope.glb" "$orate" gestures sheet --avatar nope.glb -o g.png
rm -f builtin.mp4 builtin.png words.png default.glb sheet.png probe.txt x.wav

if [[ ! -f "$avatar" ]]; then
  echo "SKIP: $avatar not available: no avatar rendering tests"
  finish
fi

# The gesture database the upper and full shots need.
if [[ -d "$data/mocap/bandai/dataset-2" ]]; then
  expect_ok "motion-db build" "$orate" -q motion-db build "$data/mocap/bandai/dataset-2" \
    --annotations "$source_dir/tests/data/motion-db/bandai.annotations.json" --connect -o g.omdb
else
  echo "SKIP: $data/mocap/bandai/dataset-2 not available: face shots only"
fi

# --- render: video + speech + still + frames
if [[ -f g.omdb ]]; then
  expect_ok "render mp4 wav png frames" "$orate" render --avatar "$avatar" --motion-db g.omdb "${small[@]}" \
    --text "Hello there, how are you today?" -o out.mp4 -o out.wav -o still.png --frames frames
  grep -q "out.mp4: 100% " err.log || bad "render: no final progress line on stderr: $(cat err.log)"
  [[ -s out.mp4 && -s out.wav && -s still.png && -d frames ]] || bad "render outputs missing: $(ls -A)"
  ffprobe -v error -show_entries stream=codec_type,codec_name,width,height,pix_fmt,duration \
    -show_entries format=duration -of json out.mp4 >probe.json 2>probe.err || bad "ffprobe out.mp4: $(cat probe.err)"
  ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
    -of csv=p=0 out.mp4 >frames.txt 2>probe.err || bad "ffprobe -count_frames: $(cat probe.err)"
  python3 - <<'PY' || bad "render mp4 contents"
import json, os, struct, wave
probe = json.load(open("probe.json"))
streams = probe["streams"]
video = [s for s in streams if s["codec_type"] == "video"]
audio = [s for s in streams if s["codec_type"] == "audio"]
assert len(video) == 1 and len(audio) == 1, streams
v, a = video[0], audio[0]
assert v["codec_name"] == "h264" and v["width"] == 320 and v["height"] == 180, v
assert v["pix_fmt"] == "yuv420p", v
assert a["codec_name"] == "aac", a
with wave.open("out.wav") as w:
    speech = w.getnframes() / w.getframerate()
video_seconds = float(v["duration"])
assert abs(video_seconds - speech) <= 1 / 30 + 1e-6, (video_seconds, speech)
assert abs(float(a["duration"]) - speech) < 0.1, (a["duration"], speech)
frames = int(open("frames.txt").read().strip().rstrip(","))
assert abs(frames - round(speech * 30)) <= 1, (frames, speech)
pngs = sorted(f for f in os.listdir("frames") if f.endswith(".png"))
assert len(pngs) == frames == len(os.listdir("frames")), (len(pngs), frames)
assert pngs[0] == "frame_00001.png" and pngs[-1] == "frame_%05d.png" % frames, (pngs[0], pngs[-1])
def png_size(path):
    b = open(path, "rb").read(24)
    assert b[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", b[16:24])
assert png_size("still.png") == (320, 180), png_size("still.png")
assert png_size("frames/" + pngs[0]) == (320, 180)
PY
  # No temporary files left beside the outputs.
  leftovers=$(ls -A | grep -e '\.tmp$' -e '^\.' || true)
  [[ -z "$leftovers" ]] || bad "render left temporary files: $leftovers"
  rm -rf frames out.mp4 out.wav still.png probe.json probe.err frames.txt

  # The full shot and MSAA, a background image, no floor, a still at a given time.
  python3 - <<'PY'
import struct, zlib
def png(path, w, h, rgb):
    raw = b"".join(b"\0" + bytes(rgb) * w for _ in range(h))
    def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                           + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
png("bg.png", 8, 8, (200, 30, 30))
PY
  expect_ok "render full msaa background image" "$orate" -q render --avatar "$avatar" --motion-db g.omdb \
    "${small[@]}" --camera full --aa msaa --background-image bg.png --no-floor --still-at 0.5 \
    --text "Look at this." -o full.png
  python3 - <<'PY' || bad "full shot still"
import subprocess
raw = subprocess.run(["ffmpeg", "-v", "error", "-i", "full.png", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
                     capture_output=True, check=True).stdout
assert len(raw) == 320 * 180 * 3, len(raw)
corner = raw[0:3]
assert abs(corner[0] - 200) <= 3 and corner[1] <= 33 and corner[2] <= 33, corner
PY
  rm -f full.png
fi

# --- say: text to video; the face shot with the face only
expect_ok "say face" "$orate" -q say "Hi." --avatar "$avatar" --camera face --no-body "${small[@]}" -o face.mp4
[[ -s face.mp4 ]] || bad "say: face.mp4 missing"
ffprobe -v error -show_entries stream=codec_name,width,height -of csv=p=0 face.mp4 >probe.txt 2>&1
grep -q "^h264,320,180" probe.txt || bad "say face.mp4 video stream: $(cat probe.txt)"
grep -q "^aac" probe.txt || bad "say face.mp4 audio stream: $(cat probe.txt)"
rm -f face.mp4 probe.txt
expect_error "say upper without body" "--no-body leaves out" "$orate" say "Hi." --avatar "$avatar" --camera upper --no-body -o x.mp4
[[ ! -e x.mp4 ]] || bad "say upper without body: x.mp4 exists"
# Without --motion-db the built-in gestures move the body.
expect_ok "say with the built-in gestures" "$orate" -q say "Hello, I have three ideas." --avatar "$avatar" "${small[@]}" -o builtin.mp4
[[ -s builtin.mp4 ]] || bad "say with the built-in gestures: no video"
rm -f builtin.mp4
expect_error "say empty text" "TEXT: text is empty" "$orate" say "  " --avatar "$avatar" --camera face -o x.mp4

# --- bad avatars
python3 - "$avatar" <<'PY'
# Variants of the avatar GLB: its JSON chunk edited, or one texture's bytes replaced.
import json, struct, sys
src = open(sys.argv[1], "rb").read()
json_length = struct.unpack("<I", src[12:16])[0]
doc = json.loads(src[20:20 + json_length])
bin_start = 20 + json_length + 8
binary = bytearray(src[bin_start:])

def write(path, doc, binary):
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(binary), 0x004E4942) + bytes(binary)
    open(path, "wb").write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)

no_skin = json.loads(json.dumps(doc))
no_skin.pop("skins")
for node in no_skin["nodes"]:
    node.pop("skin", None)
write("noskin.glb", no_skin, binary)

no_bones = json.loads(json.dumps(doc))
for i, node in enumerate(no_bones["nodes"]):
    node["name"] = "node%d" % i
write("nobones.glb", no_bones, binary)

draco = json.loads(json.dumps(doc))
draco["extensionsUsed"] = ["KHR_draco_mesh_compression"]
draco["extensionsRequired"] = ["KHR_draco_mesh_compression"]
write("draco.glb", draco, binary)

bad_texture = bytearray(binary)
view = doc["bufferViews"][doc["images"][1]["bufferView"]]
start, length = view.get("byteOffset", 0), view["byteLength"]
bad_texture[start:start + length] = (b"garbage!" * (length // 8 + 1))[:length]
write("badtexture.glb", doc, bad_texture)
PY
head -c 1000 "$avatar" >truncated.glb
# The variants are valid GLB containers (their own check: the edit kept the file loadable).
expect_ok "no-skin glb loads" "$orate" avatar info noskin.glb
expect_ok "no-bones glb loads" "$orate" avatar info nobones.glb

render_face=("$orate" -q say "Hi." --camera face "${small[@]}")
expect_error "missing avatar" "missing.glb" "${render_face[@]}" --avatar missing.glb -o x.mp4
[[ ! -e x.mp4 ]] || bad "missing avatar: x.mp4 exists"
expect_error "truncated avatar" "truncated.glb" "${render_face[@]}" --avatar truncated.glb -o x.mp4
[[ ! -e x.mp4 ]] || bad "truncated avatar: x.mp4 exists"
expect_error "avatar without skin" "noskin.glb: has no skin" "${render_face[@]}" --avatar noskin.glb -o x.mp4
[[ ! -e x.mp4 ]] || bad "avatar without skin: x.mp4 exists"
# With a WAV too: what the video needs is checked before any output is written (expect_error
# fails when x.wav is left behind).
expect_error "avatar without bones" "nobones.glb: no humanoid bones" "${render_face[@]}" --avatar nobones.glb -o x.wav -o x.mp4
[[ ! -e x.mp4 ]] || bad "avatar without bones: x.mp4 exists"
rm -f x.wav
expect_error "avatar with draco" "KHR_draco_mesh_compression" "${render_face[@]}" --avatar draco.glb -o x.mp4
grep -q "draco.glb" err.log || bad "avatar with draco: the error does not name the file: $(cat err.log)"
[[ ! -e x.mp4 ]] || bad "avatar with draco: x.mp4 exists"
expect_error "avatar texture fails to decode" "badtexture.glb" "${render_face[@]}" --avatar badtexture.glb -o x.mp4
grep -qi "image\|texture" err.log || bad "bad texture: the error does not say what: $(cat err.log)"
[[ ! -e x.mp4 ]] || bad "avatar texture fails to decode: x.mp4 exists"
expect_error "still with a bad avatar" "truncated.glb" "${render_face[@]}" --avatar truncated.glb -o x.png
[[ ! -e x.png ]] || bad "still with a bad avatar: x.png exists"
rm -f noskin.glb nobones.glb draco.glb badtexture.glb truncated.glb

# --- bad options and outputs
render_ok=("$orate" -q say "Hi." --avatar "$avatar" --camera face)
expect_error "unwritable output" "nowhere" "${render_ok[@]}" "${small[@]}" -o nowhere/x.mp4
[[ ! -e nowhere ]] || bad "unwritable output: nowhere exists"
expect_error "unwritable still" "nowhere" "${render_ok[@]}" "${small[@]}" -o nowhere/x.png
expect_error "unknown camera" "unknown camera 'wide'" "$orate" -q say "Hi." --avatar "$avatar" --camera wide -o x.mp4
[[ ! -e x.mp4 ]] || bad "unknown camera: x.mp4 exists"
expect_error "unknown aa" "unknown antialiasing 'ssaa'" "${render_ok[@]}" "${small[@]}" --aa ssaa -o x.mp4
[[ ! -e x.mp4 ]] || bad "unknown aa: x.mp4 exists"
expect_error "bad background" "--background 'blue'" "${render_ok[@]}" "${small[@]}" --background blue -o x.mp4
[[ ! -e x.mp4 ]] || bad "bad background: x.mp4 exists"
expect_error "short background" "#fff" "${render_ok[@]}" "${small[@]}" --background '#fff' -o x.mp4
expect_error "missing background image" "nope.png" "${render_ok[@]}" "${small[@]}" --background-image nope.png -o x.mp4
echo "not a picture" >notapicture.png
expect_error "bad background image" "notapicture.png" "${render_ok[@]}" "${small[@]}" --background-image notapicture.png -o x.mp4
rm -f notapicture.png
expect_error "odd width" "321" "${render_ok[@]}" --width 321 --height 180 -o x.mp4
grep -q "even" err.log || bad "odd width: the error does not say it must be even: $(cat err.log)"
[[ ! -e x.mp4 ]] || bad "odd width: x.mp4 exists"
expect_error "width too small" "width 8 is out of range" "${render_ok[@]}" --width 8 --height 180 -o x.mp4
expect_error "height too big" "height 5000 is out of range" "${render_ok[@]}" --width 320 --height 5000 -o x.mp4
expect_error "crf 99" "99" "${render_ok[@]}" "${small[@]}" --crf 99 -o x.mp4
grep -qi "crf" err.log || bad "crf 99: the error does not name the CRF: $(cat err.log)"
[[ ! -e x.mp4 ]] || bad "crf 99: x.mp4 exists"
expect_error "unknown preset" "superfast-ish" "${render_ok[@]}" "${small[@]}" --preset superfast-ish -o x.mp4
[[ ! -e x.mp4 ]] || bad "unknown preset: x.mp4 exists"
expect_error "negative still time" "still" "${render_ok[@]}" "${small[@]}" --still-at -2 -o x.png
[[ ! -e x.png ]] || bad "negative still time: x.png exists"
# Past the end of the speech: refused before any output (the .wav is not left behind).
expect_error "still past the end" "past the end of the speech" "${render_ok[@]}" "${small[@]}" --still-at 60 -o x.wav -o x.png
rm -f x.png x.wav
# --size WxH is --width and --height in one.
"${render_ok[@]}" --size 320x180 -o sized.png 2>err.log || bad "--size 320x180: $(cat err.log)"
python3 -c "import struct,sys; d=open('sized.png','rb').read(24); sys.exit(struct.unpack('>II', d[16:24]) != (320, 180))" ||
  bad "--size 320x180: sized.png is not 320x180"
rm -f sized.png
expect_error "size not WxH" "'320' is not a size like 1280x720" "${render_ok[@]}" --size 320 -o x.mp4
expect_error "size and width" "excludes" "${render_ok[@]}" --size 320x180 --width 320 -o x.mp4
expect_error "negative seed" "'-5' is not a whole number" "${render_ok[@]}" "${small[@]}" --seed -5 -o x.mp4
[[ ! -e x.mp4 ]] || bad "bad size or seed: x.mp4 exists"
: >afile
expect_error "frames folder is a file" "afile" "${render_ok[@]}" "${small[@]}" --frames afile -o x.wav -o x.mp4
[[ ! -e x.mp4 ]] || bad "frames folder is a file: x.mp4 exists"
rm -f afile x.wav
# Sizes each in range whose aspect no shot can frame: refused before the speech is written.
expect_error "aspect out of range" "aspect" "${render_ok[@]}" --width 16 --height 4320 -o x.wav -o x.mp4
rm -f x.wav
# A background image wider than any OpenGL texture: an error naming the image, before any output.
python3 - <<'PY'
import struct, zlib
w, h = 20000, 4
raw = b"".join(b"\0" + b"\x80\x40\x20" * w for _ in range(h))
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
open("wide.png", "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                             + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
PY
expect_error "background image too large" "wide.png" "${render_ok[@]}" "${small[@]}" --background-image wide.png -o x.wav -o x.mp4
rm -f wide.png x.wav

# --- a full disk: the file size limit makes the encoder's writes fail (EFBIG); orate must report
# it on one line and remove what it wrote. Lossless and larger frames so the video passes 200 KiB.
# espeak-ng 1.51 opens a PulseAudio client even when it only synthesises, and libpulse prints
# "ftruncate() failed" when the limit stops its shared memory: that line is libpulse's, not ours.
drop_pulse() { grep -v '^ftruncate() failed' err.log >err.only; mv err.only err.log; }
( ulimit -f 200; exec "$orate" -q say "Hello there, how are you today? I am fine, thank you." \
    --avatar "$avatar" --camera face --width 640 --height 360 --crf 0 --preset ultrafast -o big.mp4 ) \
  >out.log 2>err.log
status=$?
drop_pulse
if [[ $status -ne 1 ]]; then
  bad "disk full: exit $status, expected 1 ($(head -c 300 err.log))"
elif [[ $(wc -l <err.log) -ne 1 ]] || ! grep -q "^orate: error: .*big.mp4" err.log; then
  bad "disk full: stderr is not one error line naming big.mp4: $(cat err.log)"
else
  ok
fi
[[ ! -e big.mp4 ]] || bad "disk full: big.mp4 left behind ($(stat -c %s big.mp4) bytes)"
leftovers=$(ls -A | grep -v -e '^out.log$' -e '^err.log$' -e '^g.omdb$' -e '^bg.png$' || true)
[[ -z "$leftovers" ]] || bad "disk full: files left behind: $leftovers"

# The same with frames: the PNG frames' writes fail too.
mkdir -p dumps
( ulimit -f 200; exec "$orate" -q say "Hello there, how are you today?" --avatar "$avatar" --camera face \
    --width 640 --height 360 --crf 0 --preset ultrafast --frames dumps -o big.mp4 ) >out.log 2>err.log
status=$?
drop_pulse
[[ $status -eq 1 && $(wc -l <err.log) -eq 1 ]] && grep -q "^orate: error: " err.log && ok ||
  bad "disk full with frames: exit $status: $(cat err.log)"
[[ ! -e big.mp4 ]] || bad "disk full with frames: big.mp4 left behind"
leftovers=$(ls -A dumps | grep -v '^frame_[0-9]*\.png$' || true)
[[ -z "$leftovers" ]] || bad "disk full with frames: temporary frames left behind: $leftovers"
rm -rf dumps

finish
