#!/usr/bin/env bash
# Third-party MARL clients on the interplay env, as a new user runs them: installs torch and
# the clients into separate venvs (.venv-clients; BenchMARL into .venv-benchmarl, since
# benchmarl 1.5.2 needs torchrl < 0.12 and the other examples use torchrl 0.14.1), installs
# interplay from this checkout (a release build of the wheel) into each, then runs every
# example in examples/ for a few iterations from a temporary directory outside the checkout
# with INTERPLAY_ROOT unset, and prints one RESULT line per client. NOT part of CI: torch
# alone is ~5 GB with the default PyPI wheels (CUDA libraries included; PyPI has no CPU-only
# build).
#
#   scripts/clients.sh               # install what is missing, then run every client
#   CLIENTS="sb3 cleanrl" scripts/clients.sh
#   INTERPLAY_WHEEL=target/wheels/interplay-*.whl scripts/clients.sh   # reuse a built wheel
set -uo pipefail
cd "$(dirname "$0")/.."
repo="$PWD"
clients="${CLIENTS:-sb3 rllib torchrl torchrl-native cleanrl tensorboard benchmarl}"

# setup_venv DIR PACKAGE...: creates the venv if missing, installs the packages and interplay.
setup_venv() {
  local venv="$1"
  shift
  local py="$venv/bin/python"
  if [ ! -x "$py" ]; then
    python3 -m venv "$venv"
    "$py" -m pip install --quiet --upgrade pip
  fi
  echo "== client packages (into $venv) =="
  "$py" -m pip install --quiet "$@" || { echo "pip install of the clients failed"; exit 1; }
  echo "== interplay (release wheel, into $venv) =="
  if [ -n "${INTERPLAY_WHEEL:-}" ]; then
    # shellcheck disable=SC2086  # a glob is allowed
    "$py" -m pip install --quiet --force-reinstall --no-deps $INTERPLAY_WHEEL || exit 1
  else
    "$py" -m pip install --quiet --force-reinstall --no-deps "$repo" || exit 1
  fi
}

venv="${CLIENTS_VENV:-$repo/.venv-clients}"
py="$venv/bin/python"
bm_venv="${BENCHMARL_VENV:-$repo/.venv-benchmarl}"
bm_py="$bm_venv/bin/python"
if [ -n "$(printf '%s\n' $clients | grep -vx benchmarl)" ]; then
  setup_venv "$venv" torch "stable-baselines3==2.9.2" "supersuit==3.11.0" "pettingzoo==1.27.0" \
    "torchrl==0.14.1" "ray[rllib]" tensorboard
fi
case " $clients " in
  *" benchmarl "*)
    setup_venv "$bm_venv" "benchmarl==1.5.2" "torchrl==0.11.1" "tensordict==0.11.0" "torch==2.15.0"
    ;;
esac

work="$(mktemp -d)"
cp "$repo"/examples/*.py "$work"/
cd "$work" || exit 1
unset INTERPLAY_ROOT
export RAY_AUTH_MODE=disabled
status=0
results=()
run() {  # name, command...
  local name="$1"
  shift
  echo "== $name: $* =="
  local log="$work/$name.log"
  local t0=$SECONDS
  "$@" > "$log" 2>&1
  local rc=$?
  if [ "$rc" -eq 0 ]; then
    local line
    line="$(grep '^RESULT' "$log" | tail -1)"
    results+=("${line:-RESULT $name: ran, printed no figure} [$((SECONDS - t0)) s]")
    tail -n 4 "$log"
  else
    status=1
    results+=("FAILED $name (exit $rc), see $log [$((SECONDS - t0)) s]")
    tail -n 25 "$log"
  fi
}
for c in $clients; do
  case "$c" in
    sb3) run sb3 "$py" sb3_ppo.py --timesteps 2048 --copies 2 --cpus 2 --n-steps 256 ;;
    rllib) run rllib "$py" rllib_ppo.py --iterations 2 --batch 1000 --runners 1 ;;
    torchrl) run torchrl "$py" torchrl_mappo.py --iterations 3 --frames 500 ;;
    torchrl-native) run torchrl-native "$py" torchrl_mappo.py --iterations 3 --frames 2000 --native 8 ;;
    cleanrl) run cleanrl "$py" cleanrl_ppo.py --iterations 3 --n-envs 8 --n-steps 64 ;;
    benchmarl) run benchmarl "$bm_py" benchmarl_mappo.py --iterations 3 --frames 2000 --n-envs 8 ;;
    tensorboard)
      run tensorboard "$py" - <<'EOF'
import interplay, tempfile
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
out = interplay.train("scripted", ["run.iterations=2", "run.n_envs=2", "learner.ppo.n_steps=16", "run.eval_episodes=1",
                                   f"run.output_dir={tempfile.mkdtemp()}"], run_id="tb")
acc = EventAccumulator(str(out["run_dir"]))
acc.Reload()
tags = acc.Tags()["scalars"]
kl = [(e.step, round(e.value, 5)) for e in acc.Scalars("losses/approx_kl")]
print(f"RESULT tensorboard: EventAccumulator read {len(tags)} scalar tags from {out['tensorboard'].name}; "
      f"losses/approx_kl (step, value) {kl}")
EOF
      ;;
    *) echo "unknown client $c (sb3 rllib torchrl torchrl-native cleanrl tensorboard benchmarl)"; status=1 ;;
  esac
done
echo "== summary =="
printf '%s\n' "${results[@]}"
exit "$status"
