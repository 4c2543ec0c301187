#!/usr/bin/env bash
# Issue 18, item 5: beats from speech alone, through the command line a user runs (its defaults).
#
#   bench/body_beats.sh [--orate build/orate] [--motion-db DB] [--seeds 6] [--data ../shared/data]
#
# `orate animate --audio` on the ZEGGS speech (no transcript: recognition, then retrieval on the
# built-in library or DB), then `orate eval body` with the plan: strokes on onsets (z), envelope
# correlation at lag 0, the share of the speaking time the hands are still and the longest such
# stretch, the kinds' shares and the unstressed pronouns left to the rhythm. The actor's own motion
# on the same speech is the first row (bars: z at least the actor's, envelope r at least 0.5,
# still at most 20%, no still stretch over 1.5 s).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
orate="$root/build/orate"
db=""
seeds=6
data="${ORATE_DATA_DIR:-$root/../shared/data}"
while (($#)); do
  case "$1" in
    --orate) orate="$2"; shift 2 ;;
    --motion-db) db="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    *) echo "body_beats: unknown option $1" >&2; exit 2 ;;
  esac
done
take="$data/mocap/zeggs/067_Speech_2_x_1_0"
[[ -f "$take.wav" && -f "$take.bvh" ]] || { echo "body_beats: no ZEGGS take under $data" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
db_args=()
[[ -n "$db" ]] && db_args=(--motion-db "$db")

row() {  # name report.json
  python3 - "$1" "$2" <<'PY'
import json, sys
r = json.load(open(sys.argv[2]))
m = r["rhythm"]["maxima"]
s = r["still_while_speaking"]
kinds = " ".join(f"{k['kind']} {100 * k['share']:.0f}%" for k in r.get("kinds", [])[:3])
unstressed = r.get("semantic_coverage", {}).get("unstressed_pronouns", "-")
print(f"| {sys.argv[1]} | {m['z_score']:.2f} | {r['rhythm']['envelope_correlation_at_zero']:.2f} "
      f"| {100 * s['still_fraction']:.0f}% | {s['longest_seconds']:.2f} | {kinds or '-'} | {unstressed} |")
PY
}

echo "| motion | strokes z | envelope r | hands still | longest still s | top kinds | unstressed pronouns |"
echo "|---|---|---|---|---|---|---|"
"$orate" eval body "$take.bvh" --audio "$take.wav" -o "$work/actor.json" >/dev/null
row "actor (mocap)" "$work/actor.json"
for ((seed = 1; seed <= seeds; ++seed)); do
  "$orate" animate --audio "$take.wav" --seed "$seed" "${db_args[@]}" -o "$work/b.bvh" \
    -o "$work/b.json" 2>/dev/null
  "$orate" eval body "$work/b.bvh" --audio "$take.wav" --performance "$work/b.json" \
    -o "$work/r_$seed.json" >/dev/null
  row "orate, seed $seed" "$work/r_$seed.json"
done
python3 - "$work" "$seeds" <<'PY'
import json, os, sys
reports = [json.load(open(os.path.join(sys.argv[1], f"r_{s}.json"))) for s in range(1, int(sys.argv[2]) + 1)]
mean = lambda xs: sum(xs) / len(xs)
z = mean([r["rhythm"]["maxima"]["z_score"] for r in reports])
env = mean([r["rhythm"]["envelope_correlation_at_zero"] for r in reports])
still = mean([r["still_while_speaking"]["still_fraction"] for r in reports])
longest = max(r["still_while_speaking"]["longest_seconds"] for r in reports)
print(f"| orate, mean of {len(reports)} | {z:.2f} | {env:.2f} | {100 * still:.0f}% | {longest:.2f} (max) | | |")
PY
