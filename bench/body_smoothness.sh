#!/usr/bin/env bash
# Issue 18, items 1 and 4: how fast the arm joints turn in what `orate animate` makes, and
# whether it starts and ends at rest, through the command line a user runs (its defaults), with
# `orate eval body`'s turning and rest figures.
#
#   bench/body_smoothness.sh [--orate build/orate] [--motion-db DB] [--seeds 6] [--zeggs WAV]
#
# For each test text (counting, crowded, the acceptance paragraph) and, with --zeggs, the speech
# alone, and each seed: the largest turn in one frame and the largest change of angular velocity
# from one frame to the next, per joint group, in degrees per frame at 30 fps (bars: 30 and 25),
# and whether the first and last frames are at rest. Prints one row per case and the worst over
# all of them, with where it happened.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
orate="$root/build/orate"
db=""
seeds=6
zeggs=""
while (($#)); do
  case "$1" in
    --orate) orate="$2"; shift 2 ;;
    --motion-db) db="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --zeggs) zeggs="$2"; shift 2 ;;
    *) echo "body_smoothness: unknown option $1" >&2; exit 2 ;;
  esac
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
db_args=()
[[ -n "$db" ]] && db_args=(--motion-db "$db")

declare -A texts=(
  [counting]="One, two, three, the door on the left."
  [crowded]="The exit is on your left, and the stairs are on your right. Yes, thank you, that is right here."
  [paragraph]="$(cat "$root/bench/eval_body_paragraph.txt")"
)
cases=(counting crowded paragraph)
[[ -n "$zeggs" ]] && cases+=(zeggs)

printf '%-10s %4s  %-38s  %-38s  %s\n' case seed "max turn (deg/frame): sh/up/fore/hand" \
  "max accel (deg/frame^2): sh/up/fore/hand" "rest at start/end"
for name in "${cases[@]}"; do
  for ((seed = 1; seed <= seeds; ++seed)); do
    if [[ "$name" == zeggs ]]; then
      "$orate" animate --audio "$zeggs" --seed "$seed" "${db_args[@]}" -o "$work/b.bvh" \
        -o "$work/b.json" 2>/dev/null
      cp "$zeggs" "$work/b.wav"
    else
      "$orate" animate --text "${texts[$name]}" --seed "$seed" "${db_args[@]}" -o "$work/b.bvh" \
        -o "$work/b.json" -o "$work/b.wav" 2>/dev/null
    fi
    "$orate" eval body "$work/b.bvh" --audio "$work/b.wav" --performance "$work/b.json" \
      -o "$work/r_${name}_$seed.json" >/dev/null
    python3 - "$work/r_${name}_$seed.json" "$name" "$seed" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
r = report["turning"]["groups"]
rest = report["rest"]
order = ["shoulder", "upper_arm", "forearm", "hand"]
speed = "/".join(f"{r[g]['max_speed']:.1f}" if g in r else "-" for g in order)
accel = "/".join(f"{r[g]['max_acceleration']:.1f}" if g in r else "-" for g in order)
ends = "/".join("yes" if rest[k] else "no" for k in ("starts_at_rest", "ends_at_rest"))
print(f"{sys.argv[2]:<10} {sys.argv[3]:>4}  {speed:<38}  {accel:<38}  {ends}")
PY
  done
done
python3 - "$work" <<'PY'
import glob, json, os, sys
worst_speed = worst_accel = (0, "")
not_at_rest = []
for path in glob.glob(os.path.join(sys.argv[1], "r_*.json")):
    case = os.path.basename(path)[2:-5]
    report = json.load(open(path))
    if not (report["rest"]["starts_at_rest"] and report["rest"]["ends_at_rest"]):
        not_at_rest.append(case)
    for g, v in report["turning"]["groups"].items():
        if v["max_speed"] > worst_speed[0]:
            worst_speed = (v["max_speed"], f"{case}: {v['max_speed_joint']} at {v['max_speed_time']:.2f} s")
        if v["max_acceleration"] > worst_accel[0]:
            worst_accel = (v["max_acceleration"],
                           f"{case}: {v['max_acceleration_joint']} at {v['max_acceleration_time']:.2f} s")
print(f"worst turn {worst_speed[0]:.1f} deg/frame ({worst_speed[1]}); "
      f"worst acceleration {worst_accel[0]:.1f} deg/frame^2 ({worst_accel[1]}); "
      f"not at rest at an end: {', '.join(sorted(not_at_rest)) or 'none'}")
PY
