"""interplay.evaluate runs the benchmark protocol: its metrics equal the Rust evaluation's."""

import json

import numpy as np
import pytest

import interplay

# Scripted references keep the test fast (no retargeting); the protocol is the same.
FAST = ["data.source=scripted", "env.episode_s=0.3"]


def rust_eval(tmp_path, policy):
    out = tmp_path / f"{policy}.json"
    argv = ["interplay", "benchmark", "eval", "Hug-H1-v0", "--policy", policy, "--out", str(out)]
    for s in FAST:
        argv += ["--set", s]
    assert interplay.cli_main(argv) == 0
    return json.loads(out.read_text())


def test_python_zero_policy_matches_the_rust_protocol(tmp_path):
    calls = []

    def zero(obs):
        calls.append(obs.shape)
        assert obs.dtype == np.float32
        return np.zeros((obs.shape[0], 19), np.float32)

    py = interplay.evaluate(zero, "Hug-H1-v0", overrides=FAST, policy_name="zero")
    rust = rust_eval(tmp_path, "zero")
    assert py == rust
    assert len(calls) == py["steps"] and py["steps"] > 0
    assert py["report"]["all"]["episodes"] == 4  # 2 scripted clips x 2 episodes


def test_dict_policies_and_a_moving_policy_give_other_metrics(tmp_path):
    zero = interplay.evaluate(lambda o: {a: np.zeros(19) for a in o}, "Hug-H1-v0", FAST, dict_io=True)
    push = interplay.evaluate(lambda o: np.full((2, 19), 0.5), "Hug-H1-v0", FAST)
    assert zero["report"] == rust_eval(tmp_path, "zero")["report"]
    assert push["report"]["all"] != zero["report"]["all"]


def test_bad_task_and_bad_actions_raise_clear_errors():
    with pytest.raises(interplay.InterplayError, match="unknown task `Nope-v0`"):
        interplay.evaluate(lambda o: o, "Nope-v0")
    with pytest.raises(interplay.EnvError, match=r"shape \(5,\), expected \(2, 19\)"):
        interplay.evaluate(lambda o: np.zeros(5, np.float32), "Hug-H1-v0", FAST)


def test_the_task_list_has_the_frozen_ids():
    ids = [t for t, _ in interplay.benchmark.tasks()]
    assert "InteractionTrack-H1-v0" in ids and "Hug-H1-v0" in ids
