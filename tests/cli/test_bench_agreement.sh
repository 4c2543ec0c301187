#!/usr/bin/env bash
# Issue 18, item 7: the bench measures the product path. `orate animate` (the command a user
# runs, its defaults) and `bench/eval_body --builtin --text` (the facade it calls,
# pipeline::analyze + pipeline::animate_body) plan the same body motion for the same text and
# seed, node for node, and eval_body's coverage counts agree with `orate eval body`'s; and the
# same for the speech alone (`orate animate --audio`, `eval_body --builtin --audio`).
#
#   test_bench_agreement.sh ORATE EVAL_BODY WORKDIR
set -euo pipefail
orate="$(realpath "$1")"
eval_body="$(realpath "$2")"
work="$3"
rm -rf "$work"
mkdir -p "$work"
cd "$work"
export ORATE_CACHE_DIR="$work/cache"
bad() { echo "FAIL: $*" >&2; exit 1; }

text="One, two, three, the door on the left. Thank you, and see you here next week."
for seed in 1 3; do
  "$orate" animate --text "$text" --seed "$seed" -o cli.json -o cli.bvh -o cli.wav 2>/dev/null ||
    bad "orate animate (seed $seed)"
  "$eval_body" --builtin --text "$text" --first-seed "$seed" --seeds 1 --plan-out bench.json \
    > bench.txt 2>/dev/null || bad "eval_body (seed $seed)"
  "$orate" eval body cli.bvh --audio cli.wav --performance cli.json -o eval.json >/dev/null ||
    bad "orate eval body (seed $seed)"
  python3 - "$seed" <<'PY' || bad "the CLI and the bench disagree (seed $1)"
import json, re, sys
seed = sys.argv[1]
cli = json.load(open("cli.json"))["body"]["plan"]
bench = json.load(open("bench.json"))
if cli["nodes"] != bench["nodes"]:
    for i, (a, b) in enumerate(zip(cli["nodes"], bench["nodes"])):
        if a != b:
            sys.exit(f"seed {seed}: node {i} differs: cli {a} bench {b}")
    sys.exit(f"seed {seed}: {len(cli['nodes'])} nodes from the CLI, {len(bench['nodes'])} from the bench")
for field in ("total_cost", "beat_fallback", "unstressed_pronouns", "pauses"):
    if cli[field] != bench[field]:
        sys.exit(f"seed {seed}: {field} differs: cli {cli[field]} bench {bench[field]}")
if not cli["nodes"]:
    sys.exit("no nodes planned")
# The bench's coverage row ("covered/tags" for the seed) against orate eval body's.
row = [line for line in open("bench.txt") if line.startswith("| One, two")]
if len(row) != 1:
    sys.exit("no coverage row in the bench's output")
covered, tags = map(int, re.findall(r"(\d+)/(\d+) \|\s*$", row[0])[0])
report = json.load(open("eval.json"))["semantic_coverage"]
if (covered, tags) != (report["covered"], report["tags"]):
    sys.exit(f"seed {seed}: coverage {covered}/{tags} in the bench, "
             f"{report['covered']}/{report['tags']} from orate eval body")
print(f"seed {seed}: {len(cli['nodes'])} nodes agree; coverage {covered}/{tags} in both")
PY
done

# The speech alone (no text: recognised), as the rhythm rows of eval_body make it: the TTS speech
# of the text above.
for seed in 1 3; do
  "$orate" animate --audio cli.wav --seed "$seed" -o audio.json 2>/dev/null ||
    bad "orate animate --audio (seed $seed)"
  "$eval_body" --builtin --audio cli.wav --first-seed "$seed" --seeds 1 --plan-out bench_audio.json \
    > /dev/null 2>&1 || bad "eval_body --audio (seed $seed)"
  python3 - "$seed" <<'PY' || bad "the CLI and the bench disagree on the speech alone (seed $1)"
import json, sys
seed = sys.argv[1]
cli = json.load(open("audio.json"))["body"]["plan"]
bench = json.load(open("bench_audio.json"))
for field in ("nodes", "total_cost", "beat_fallback", "unstressed_pronouns", "pauses"):
    if cli[field] != bench[field]:
        sys.exit(f"seed {seed}: {field} differs")
if not cli["nodes"]:
    sys.exit("no nodes planned")
print(f"seed {seed}, speech alone: {len(cli['nodes'])} nodes agree")
PY
done
echo "test_bench_agreement: ok"
