#!/usr/bin/env bash
# The whole interplay test suite, on a machine with only the Rust toolchain and
# Python 3 with pip: builds the workspace, runs the Rust tests, checks every
# experiment YAML, recomputes the benchmark's baseline rows, builds the Python package
# into .venv and runs pytest.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== Rust tests =="
cargo test --workspace --locked

echo "== Experiment configs =="
cargo build --locked -p interplay-cli
found=0
# Tasks on a user's dataset (Inter-X) name no data.path; check them against an empty folder.
datadir=$(mktemp -d)
trap 'rm -rf "$datadir"' EXIT
while IFS= read -r -d '' f; do
  found=$((found + 1))
  case "$f" in
    experiments/grids/*) ./target/debug/interplay grid "$f" --dry-run > /dev/null ;;
    experiments/tasks/*InterX*) ./target/debug/interplay config check "$f" --set "data.path=$datadir" ;;
    # A layer is not an experiment on its own: check it as the presets use it, over base.yaml.
    experiments/layers/*)
      printf 'extends: [%s, %s]\nname: layer-check\n' "$PWD/experiments/base.yaml" "$PWD/$f" > "$datadir/layer.yaml"
      ./target/debug/interplay config check "$datadir/layer.yaml" ;;
    *) ./target/debug/interplay config check "$f" ;;
  esac
done < <(find experiments -name '*.yaml' -print0 | sort -z)
echo "checked $found experiment files"

echo "== Benchmark baselines =="
# The zero-action and random rows of every built-in task, recomputed with the evaluation
# protocol (retargeting, physics and metrics included) and compared with docs/leaderboard.json.
# Release build: the retargeting of the 16 test clips at paper settings takes ~1 min there.
cargo build --release --locked -p interplay-cli
./target/release/interplay benchmark baselines --check

echo "== Learning regression =="
# A short clip where the untrained policy falls and 150 PPO iterations make both robots
# go through (experiments/regression/learning.yaml).
scripts/learning_check.sh

echo "== Python package =="
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "maturin>=1.16,<2"
# The extension in the dev profile (dependencies at opt-level 2, shared with the CLI build
# above); `--extras test` installs pyproject's [test] extra: pytest, pettingzoo, gymnasium.
# Ray (the [ray] extra) stays out: its grid test skips without it.
VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" maturin develop --quiet --locked --extras test

echo "== Python tests =="
set +e
.venv/bin/python -m pytest -q tests
status=$?
set -e
if [ "$status" -eq 5 ]; then
  echo "pytest collected no tests (no Python tests yet)"
  status=0
fi
exit "$status"
