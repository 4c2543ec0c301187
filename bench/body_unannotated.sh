#!/usr/bin/env bash
# Issue 18, item 6: a motion database built from a plain folder of unannotated takes of mixed
# styles, through the command line a user runs (its defaults). For each half of the ZEGGS take:
# the folder holds the other half (its BVH cut at frame 1032) and the 81 Bandai takes without
# their annotation sidecars; `orate motion-db build` makes the database, `orate animate --audio`
# the half's speech on it for each seed, and `orate eval body` measures it against that speech
# (strokes on onsets z, envelope r at lag 0, hands still, diversity against the next seed). The
# actor's own half on its speech is the reference (issue 4's bars: rhythm at least the actor's,
# diversity).
#
#   bench/body_unannotated.sh [--orate build/orate] [--seeds 6] [--data ../shared/data]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
orate="$root/build/orate"
seeds=6
data="${ORATE_DATA_DIR:-$root/../shared/data}"
while (($#)); do
  case "$1" in
    --orate) orate="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    *) echo "body_unannotated: unknown option $1" >&2; exit 2 ;;
  esac
done
take="$data/mocap/zeggs/067_Speech_2_x_1_0"
bandai="$data/mocap/bandai"
[[ -f "$take.wav" && -f "$take.bvh" && -d "$bandai" ]] ||
  { echo "body_unannotated: no ZEGGS take or Bandai folder under $data" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
split=1032

# The take's halves: BVH frames [0, split) and [split, end), the WAV at the same time.
python3 - "$take" "$work" "$split" <<'PY'
import sys, wave
take, work, split = sys.argv[1], sys.argv[2], int(sys.argv[3])
lines = open(take + ".bvh").read().splitlines()
at = next(i for i, l in enumerate(lines) if l.startswith("Frames:"))
frame_time = float(lines[at + 1].split(":")[1])
frames = lines[at + 2:]
for name, part in (("first", frames[:split]), ("second", frames[split:])):
    with open(f"{work}/{name}.bvh", "w") as out:
        out.write("\n".join(lines[:at] + [f"Frames: {len(part)}", lines[at + 1]] + part) + "\n")
audio = wave.open(take + ".wav")
rate, width, channels = audio.getframerate(), audio.getsampwidth(), audio.getnchannels()
samples = audio.readframes(audio.getnframes())
cut = round(split * frame_time * rate) * width * channels
for name, part in (("first", samples[:cut]), ("second", samples[cut:])):
    with wave.open(f"{work}/{name}.wav", "wb") as out:
        out.setnchannels(channels)
        out.setsampwidth(width)
        out.setframerate(rate)
        out.writeframes(part)
PY

row() {  # name report.json [diversity.json]
  python3 - "$@" <<'PY'
import json, sys
r = json.load(open(sys.argv[2]))
d = json.load(open(sys.argv[3]))["diversity"]["mean_distance_cm"] if len(sys.argv) > 3 else None
s = r["still_while_speaking"]
print(f"| {sys.argv[1]} | {r['rhythm']['maxima']['z_score']:.2f} | "
      f"{r['rhythm']['envelope_correlation_at_zero']:.2f} | {100 * s['still_fraction']:.0f}% | "
      + (f"{d:.2f} |" if d is not None else "- |"))
PY
}

echo "| motion | strokes z | envelope r | hands still | diversity cm |"
echo "|---|---|---|---|---|"
for speech in first second; do
  other=$([[ $speech == first ]] && echo second || echo first)
  folder="$work/db_$speech"
  mkdir -p "$folder"
  cp "$work/$other.bvh" "$folder/zeggs_$other.bvh"
  find "$bandai" -name '*.bvh' -exec ln -s {} "$folder/" \;
  "$orate" -q motion-db build "$folder" --skeleton "$folder/zeggs_$other.bvh" -o "$work/$speech.omdb"
  "$orate" eval body "$work/$speech.bvh" --audio "$work/$speech.wav" -o "$work/actor.json" >/dev/null
  row "actor, $speech half" "$work/actor.json"
  for ((seed = 1; seed <= seeds + 1; ++seed)); do
    "$orate" -q animate --audio "$work/$speech.wav" --motion-db "$work/$speech.omdb" --seed "$seed" \
      -o "$work/s$seed.bvh" -o "$work/s$seed.json" 2>/dev/null
  done
  for ((seed = 1; seed <= seeds; ++seed)); do
    "$orate" eval body "$work/s$seed.bvh" --audio "$work/$speech.wav" --performance "$work/s$seed.json" \
      --other "$work/s$((seed + 1)).bvh" -o "$work/r_${speech}_$seed.json" >/dev/null
    row "orate, $speech half, seed $seed" "$work/r_${speech}_$seed.json" "$work/r_${speech}_$seed.json"
  done
done
python3 - "$work" "$seeds" <<'PY'
import json, sys
work, seeds = sys.argv[1], int(sys.argv[2])
reports = [json.load(open(f"{work}/r_{h}_{s}.json")) for h in ("first", "second") for s in range(1, seeds + 1)]
mean = lambda xs: sum(xs) / len(xs)
print(f"| orate, mean of {len(reports)} | {mean([r['rhythm']['maxima']['z_score'] for r in reports]):.2f} | "
      f"{mean([r['rhythm']['envelope_correlation_at_zero'] for r in reports]):.2f} | "
      f"{100 * mean([r['still_while_speaking']['still_fraction'] for r in reports]):.0f}% | "
      f"{mean([r['diversity']['mean_distance_cm'] for r in reports]):.2f} |")
PY
