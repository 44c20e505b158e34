#!/usr/bin/env bash
# The CI-sized learning regression test (docs/training.md): train
# experiments/regression/learning.yaml with the release CLI into a temporary folder and
# check that the untrained policy fails there while the trained one succeeds. (E_MPJPE is
# printed, not compared: the untrained episodes end early, so theirs averages fewer
# frames.) Needs `cargo build --release -p interplay-cli` first (scripts/test.sh does it).
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
start=$(date +%s)
./target/release/interplay train experiments/regression/learning.yaml \
  --set "run.output_dir=$out" > "$out/train.log" || { cat "$out/train.log"; exit 1; }
echo "trained in $(( $(date +%s) - start )) s"
python3 - "$out/learning-regression/seed0/eval.json" <<'PY'
import json, sys

run = json.load(open(sys.argv[1]))
before, after = run["initial"], run["final"]
print(f"success {before['success_rate']:.2f} -> {after['success_rate']:.2f}, "
      f"E_MPJPE {before['mpjpe_mm']:.1f} -> {after['mpjpe_mm']:.1f} mm")
failures = []
# Without a failing start the check would not be testing learning.
if before["success_rate"] > 0.25:
    failures.append("the untrained policy already succeeds: the clip no longer tests learning")
if after["success_rate"] < 0.75:
    failures.append("the trained policy's success is below 0.75")
for f in failures:
    print("learning check failed:", f)
sys.exit(1 if failures else 0)
PY
