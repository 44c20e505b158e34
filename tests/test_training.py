"""interplay.train / eval / grid and the console script, on tiny budgets."""

import json
import os
import subprocess
import sys
import textwrap

import pytest

import interplay
from interplay import cli

from conftest import TINY_TRAIN


def test_train_then_eval(tmp_path):
    sets = TINY_TRAIN + [f"run.output_dir={tmp_path}"]
    out = interplay.train("scripted", sets, run_id="t")
    run = out["run_dir"]
    assert run == tmp_path / "scripted" / "t"
    assert out["summary"]["iterations"] == 2
    assert (run / "eval.json").is_file() and (run / "metrics.jsonl").is_file()
    assert len((run / "metrics.jsonl").read_text().splitlines()) == 2
    # A TensorBoard event file with the CleanRL names, one scalar row per iteration.
    from interplay import tensorboard

    assert out["tensorboard"].parent == run
    scalars = tensorboard.read_scalars(out["tensorboard"])
    assert len(scalars["losses/approx_kl"]) == 2 and len(scalars["charts/SPS"]) == 2
    assert scalars["charts/episodic_return"], "logged in the iterations where an episode ended"
    with pytest.raises(interplay.ConfigError, match="episodes must be >= 1"):
        interplay.eval(run, episodes=0)
    report = interplay.eval(run, episodes=1)
    assert report["iteration"] == 2 and report["episodes"] == 1
    assert report["checkpoint"].endswith("iter_000002.safetensors")
    assert 0.0 <= report["all"]["success_rate"] <= 1.0
    with pytest.raises(interplay.ConfigError, match="config.resolved.yaml"):
        interplay.eval(tmp_path)  # not a run directory
    for f in (run / "checkpoints").iterdir():
        f.write_bytes(b"truncated")
    with pytest.raises(interplay.TrainError, match="no valid iter_"):
        interplay.eval(run)


def test_train_follows_the_run_directory_rules(tmp_path):
    # As `interplay train`: a run is never overwritten unless asked to (docs/reliability.md).
    sets = TINY_TRAIN + [f"run.output_dir={tmp_path}", "run.iterations=1"]
    run = interplay.train("scripted", sets, run_id="r")["run_dir"]
    with pytest.raises(interplay.TrainError, match=r"holds a run already \(completed\).*resume=True"):
        interplay.train("scripted", sets, run_id="r")
    # More iterations continue the run; its first config is kept beside the new one.
    more = interplay.train("scripted", sets + ["run.iterations=2"], run_id="r", resume=True)
    assert more["summary"]["iterations"] == 2
    assert len((run / "metrics.jsonl").read_text().splitlines()) == 2
    assert len(list(run.glob("config.*.yaml"))) == 2
    # A changed network does not resume unless forced; force replaces the run. (The override
    # uses the section's old name, `algo`, which still loads and is reported at its new place.)
    with pytest.raises(interplay.TrainError, match="learner.ppo.network.actor_hidden"):
        interplay.train("scripted", sets + ["algo.network.actor_hidden=[8]"], run_id="r", resume=True)
    interplay.train("scripted", sets, run_id="r", force=True)
    assert len((run / "metrics.jsonl").read_text().splitlines()) == 1
    assert [p.name for p in run.glob("config.*.yaml")] == ["config.resolved.yaml"]
    with pytest.raises(interplay.ConfigError, match="run id"):
        interplay.train("scripted", sets, run_id="../x")


def _grid(tmp_path):
    grid = tmp_path / "tiny.grid.yaml"
    exp = os.path.abspath("experiments/scripted.yaml")
    sets = TINY_TRAIN + [f"run.output_dir={tmp_path / 'runs'}", "run.iterations=1"]
    grid.write_text(
        textwrap.dedent(
            f"""\
            name: tiny
            experiments: [{exp}]
            seeds: [0, 1]
            set: {json.dumps(sets)}
            """
        )
    )
    return grid


def test_grid_local_and_resume(tmp_path):
    grid = _grid(tmp_path)
    cells = interplay.grid_cells(grid)["cells"]
    assert [c["seed"] for c in cells] == [0, 1]
    first = interplay.grid(grid, workers=1, threads=1)
    assert [o["status"] for o in first] == ["completed", "completed"]
    again = interplay.grid(grid, workers=1, threads=1)
    assert [o["status"] for o in again] == ["skipped", "skipped"]
    with pytest.raises(ValueError, match="unknown grid backend"):
        interplay.grid(grid, backend="slurm")


def test_trainer_checkpoint_resumes_exactly(tmp_path):
    # Like the Rust trainer, save() restarts the episodes from a seed of the iteration, so a
    # run resumed from the checkpoint continues exactly as the run that saved it.
    sets = TINY_TRAIN + ["run.iterations=3"]
    path = "experiments/scripted.yaml"
    first = interplay._core.Trainer(path, sets, 1, None)
    assert first.iterations == 3
    first.train_iteration()
    first.train_iteration()
    ckpt = tmp_path / "t.safetensors"
    first.save(str(ckpt))
    want = first.train_iteration()
    resumed = interplay._core.Trainer(path, sets, 1, str(ckpt))
    assert resumed.iteration == 2
    got = resumed.train_iteration()
    assert resumed.iteration == 3
    assert set(got) == set(want)
    for key in set(want) - {"charts/SPS"}:
        assert got[key] == want[key], key
    # The check can fail: one more iteration is not the same iteration.
    assert resumed.train_iteration()["charts/global_step"] != want["charts/global_step"]


def test_trainer_runs_the_learner_the_yaml_selects(tmp_path):
    # `learner.name` picks the registered example learner; its checkpoint resumes exactly too.
    sets = TINY_TRAIN + [
        "learner.name=constant_search",
        "learner.constant_search={sigma: 0.2, steps: 3}",
    ]
    path = "experiments/scripted.yaml"
    first = interplay._core.Trainer(path, sets, 1, None)
    m = first.train_iteration()
    assert m["search/best_score"] >= m["search/candidate_score"]
    assert first.env_steps == 3
    ckpt = tmp_path / "cs.safetensors"
    first.save(str(ckpt))
    want = first.train_iteration()
    resumed = interplay._core.Trainer(path, sets, 1, str(ckpt))
    assert resumed.iteration == 1
    assert resumed.train_iteration() == want
    report = json.loads(resumed.evaluate(1))
    assert report["all"]["episodes"] == 1
    with pytest.raises(interplay.TrainError, match="written by learner `constant_search`"):
        interplay._core.Trainer(path, TINY_TRAIN, 1, str(ckpt))


def test_console_script(tmp_path, capfd):
    assert cli.main(["config", "check", "experiments/quickstart.yaml"]) == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text("extends: nowhere.yaml\n")
    assert cli.main(["config", "check", str(bad)]) == 2
    assert "nowhere.yaml" in capfd.readouterr().err
    # As a process: the Rust stdout is flushed before Python exits (JSON without a newline).
    cmd = [sys.executable, "-m", "interplay.cli", "config", "show", "experiments/quickstart.yaml", "--json"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    assert json.loads(out[out.index("{") :])["name"] == "quickstart"


def test_ray_grid(tmp_path):
    pytest.importorskip("ray")
    grid = _grid(tmp_path)
    results = interplay.grid(grid, backend="ray", storage_path=tmp_path / "ray", ray_init={"num_cpus": 2})
    assert sorted(r["status"] for r in results) == ["completed", "completed"]
    for r in results:
        assert r["metrics"]["iteration"] == 1
        assert "eval/success_rate" in r["metrics"]
    again = interplay.grid(grid, backend="ray", storage_path=tmp_path / "ray", resume=True)
    assert sorted(r["status"] for r in again) == ["completed", "completed"]
