"""What third-party clients rely on (no torch needed): envs that pickle and deepcopy, finite
bounds, presets bundled with the package, one episode-end rule, TensorBoard event files."""

import copy
import json
import os
import pickle
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

import interplay  # noqa: E402
from interplay import _paths  # noqa: E402
from interplay import tensorboard as tb  # noqa: E402

from conftest import SHORT, make_parallel  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def _actions(env, rng, scale=1.0):
    return {a: (scale * rng.standard_normal(env.action_space(a).shape)).astype(np.float32) for a in env.agents}


def _trace(env, steps, seed=5):
    """``reset()`` (no seed: the next episode of the env's sequence), then ``steps`` steps with
    fixed pseudo-random actions (resetting when an episode ends); every output kept."""
    rng = np.random.default_rng(seed)
    out = [env.reset()]
    for _ in range(steps):
        if not env.agents:
            out.append(env.reset())
        out.append(env.step(_actions(env, rng)))
        out.append(env.state())
    return out


def _same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and np.array_equal(a, b)
    return type(a) is type(b) and a == b


# ---------------------------------------------------------------- pickle / deepcopy


def test_parallel_env_pickle_and_deepcopy_step_bit_identically():
    env = make_parallel()
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(7):  # mid-episode: the copies start the *next* episode, like the original
        env.step(_actions(env, rng))
    pickled = pickle.loads(pickle.dumps(env))
    deep = copy.deepcopy(env)
    assert pickled is not env and pickled.vec_env is not env.vec_env
    for other in (pickled, deep):
        assert other.possible_agents == env.possible_agents
        assert other.observation_space("humanoid_0") == env.observation_space("humanoid_0")
        assert other.action_space("humanoid_1") == env.action_space("humanoid_1")
        assert other.max_cycles == env.max_cycles
    ref = _trace(env, 40)
    assert _same(ref, _trace(pickled, 40)), "a pickled env must step bit-identically"
    assert _same(ref, _trace(deep, 40)), "a deep copy must step bit-identically"


def test_vec_env_pickle_round_trip(tmp_path):
    vec = interplay.VecEnv(2, "scripted", SHORT)
    vec.end_iteration()  # a curriculum state that must travel too
    copy_ = pickle.loads(pickle.dumps(vec))
    assert copy_.n_envs == 2 and copy_.eval is False
    assert copy_._env.schedule_state() == vec._env.schedule_state()
    # The resolved config (with its paths made absolute) is carried, not the file name.
    assert copy_._env.portable_config() == vec._env.portable_config()
    rng = np.random.default_rng(1)
    a, b = vec.reset(9), copy_.reset(9)
    for _ in range(30):
        assert all(_same(a[k], b[k]) for k in a)
        act = rng.standard_normal((2, 2, vec.act_dim)).astype(np.float32)
        a, b = vec.step(act), copy_.step(act)


def test_pickled_config_survives_a_deleted_file(tmp_path):
    src = REPO / "experiments"
    (tmp_path / "exp.yaml").write_text(
        f"extends: {json.dumps(str(src / 'scripted.yaml'))}\nname: tmp\nenv:\n  episode_s: 0.5\n"
    )
    env = interplay.parallel_env(str(tmp_path / "exp.yaml"))
    blob = pickle.dumps(env)
    (tmp_path / "exp.yaml").unlink()
    restored = pickle.loads(blob)
    obs, _ = restored.reset(seed=0)
    assert set(obs) == {"humanoid_0", "humanoid_1"}


# ---------------------------------------------------------------- bounds


def test_spaces_are_finite_and_hold_every_observation():
    env = make_parallel()
    spaces = [env.observation_space(a) for a in env.possible_agents]
    spaces += [env.action_space(a) for a in env.possible_agents] + [env.state_space]
    for s in spaces:
        assert np.isfinite(s.low).all() and np.isfinite(s.high).all()
    act = env.action_space("humanoid_0")
    assert act.high.max() == interplay.vec_env.DEFAULT_ACTION_CLIP
    assert env.observation_space("humanoid_0").high.max() == interplay.vec_env.DEFAULT_OBS_CLIP
    # The 0/1 contact masks report their own bounds, every other term the clip.
    space, start = env.observation_space("humanoid_0"), 0
    for term, dim in env.unwrapped._vec.observation_layout(0)["policy"]:
        want = (0.0, 1.0) if term in ("contact_state", "ref_contact_self", "ref_contact_partner") else (-100.0, 100.0)
        assert (space.low[start : start + dim] == want[0]).all(), term
        assert (space.high[start : start + dim] == want[1]).all(), term
        start += dim
    assert start == space.shape[0]
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(2)
    while env.agents:
        for a, o in obs.items():
            assert env.observation_space(a).contains(o), a
        assert env.state_space.contains(env.state())
        obs, *_ = env.step(_actions(env, rng, scale=30.0))


def test_actions_beyond_the_bound_are_clipped_and_clips_are_configurable():
    a, b = make_parallel(), make_parallel()
    a.reset(seed=4)
    b.reset(seed=4)
    big = {ag: np.full(19, 1e6, np.float32) for ag in a.agents}
    at_clip = {ag: np.full(19, interplay.vec_env.DEFAULT_ACTION_CLIP, np.float32) for ag in a.agents}
    assert _same(a.step(big), b.step(at_clip))
    small = make_parallel(action_clip=2.0, obs_clip=5.0)
    assert small.action_space("humanoid_0").high.max() == 2.0
    obs, _ = small.reset(seed=0)
    assert max(np.abs(o).max() for o in obs.values()) <= 5.0
    with pytest.raises(ValueError, match="action_clip"):
        make_parallel(action_clip=float("inf"))
    with pytest.raises(interplay.EnvError, match="non-finite action in env 0, agent 0"):
        small.step({ag: np.full(19, np.nan, np.float32) for ag in small.agents})


def test_clip_keys_from_the_experiment_yaml_reach_the_boxes(tmp_path):
    yaml = tmp_path / "clipped.yaml"
    yaml.write_text(
        f"extends: {json.dumps(str(REPO / 'experiments/scripted.yaml'))}\n"
        "env:\n  episode_s: 0.5\n  action: {clip: 2.0}\n  observations: {clip: 5.0}\n"
    )
    env = interplay.parallel_env(str(yaml))
    assert env.action_space("humanoid_0").high.max() == 2.0 and env.action_space("humanoid_0").low.min() == -2.0
    assert env.observation_space("humanoid_0").high.max() == 5.0 and env.state_space.high.max() == 5.0
    obs, _ = env.reset(seed=0)
    assert max(np.abs(o).max() for o in obs.values()) <= 5.0
    assert pickle.loads(pickle.dumps(env)).action_space("humanoid_0").high.max() == 2.0
    vec = interplay.VecEnv(1, str(yaml))
    assert (vec.action_clip, vec.obs_clip) == (2.0, 5.0)
    assert interplay.VecEnv(1, str(yaml), action_clip=3.0).action_clip == 3.0  # the argument wins
    # the same keys as overrides; the defaults when the YAML has none
    over = interplay.parallel_env("scripted", overrides={**SHORT, "env.action.clip": 4.0})
    assert over.action_space("humanoid_0").high.max() == 4.0
    assert make_parallel().observation_space("humanoid_0").high.max() == interplay.vec_env.DEFAULT_OBS_CLIP
    with pytest.raises(interplay.ConfigError, match="action.clip"):
        interplay.parallel_env("scripted", overrides={**SHORT, "env.action.clip": -1.0})


# ---------------------------------------------------------------- episode-end rule


def _episode_ends(env, episodes, scale, seed):
    rng = np.random.default_rng(seed)
    ends = []
    for ep in range(episodes):
        env.reset(seed=seed + ep)
        while env.agents:
            before = list(env.agents)
            _, _, terms, truncs, infos = env.step(_actions(env, rng, scale))
            assert set(terms) == set(truncs) == set(before)
            if not env.agents:
                ends.append((terms, truncs, infos))
            else:
                assert not any(terms.values()) and not any(truncs.values())
    return ends


def test_episode_end_rule_one_flag_for_both_robots():
    env = interplay.parallel_env("scripted", env__episode_s=1.5)
    falls = _episode_ends(env, 4, scale=10.0, seed=0)  # wild actions: robots fall
    calm = _episode_ends(make_parallel(), 2, scale=0.0, seed=0)  # zero actions: the time limit
    seen = set()
    for terms, truncs, infos in falls + calm:
        # RLlib's ParallelPettingZooEnv: __all__ = all terminated or all truncated.
        assert all(terms.values()) or all(truncs.values())
        assert not (any(terms.values()) and any(truncs.values())), (terms, truncs)
        fell = {a: i["fell"] for a, i in infos.items()}
        if all(terms.values()):
            seen.add("terminated")
            assert any(fell.values()), "terminated without a fall"
        else:
            seen.add("truncated")
            assert not any(fell.values())
        assert all("episode" in i for i in infos.values())
    assert seen == {"terminated", "truncated"}, f"both endings must be exercised, saw {seen}"


def test_max_cycles_truncates_both():
    env = make_parallel(max_cycles=3)
    env.reset(seed=0)
    for _ in range(3):
        _, _, terms, truncs, _ = env.step(_actions(env, np.random.default_rng(0), 0.0))
    assert env.agents == [] and all(truncs.values()) and not any(terms.values())
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


# ---------------------------------------------------------------- bundled presets


def test_presets_and_tasks_are_listed():
    presets, tasks = interplay.presets(), interplay.tasks()
    assert {"quickstart", "scripted", "harmanoid", "ablations/vanilla", "baselines/hover"} <= set(presets)
    assert "base" not in presets
    assert {"InteractionTrack-H1-v0", "Handshake-H1-v0", "Hug-H1-v0"} <= set(tasks)
    assert sorted(t for t, _ in interplay.benchmark.tasks()) == sorted(tasks)  # the registry's ids


def test_bundle_is_the_checkout_copy(tmp_path, monkeypatch):
    monkeypatch.setenv("INTERPLAY_CACHE_DIR", str(tmp_path / "cache"))
    root = _paths.bundle_root()
    assert root.parent == tmp_path / "cache" and (root / ".complete").is_file()
    bundled = sorted(p.relative_to(root / "experiments") for p in (root / "experiments").rglob("*.yaml"))
    source = sorted(p.relative_to(REPO / "experiments") for p in (REPO / "experiments").rglob("*.yaml"))
    assert bundled == source, "every experiment YAML is bundled (rebuild the package after adding one)"
    for rel in source:
        assert (root / "experiments" / rel).read_bytes() == (REPO / "experiments" / rel).read_bytes(), rel
    assert (root / "assets/robots/h1/h1.urdf").read_bytes() == (REPO / "assets/robots/h1/h1.urdf").read_bytes()
    assert _paths.bundle_root() == root  # written once


def test_bundled_preset_resolves_inside_the_bundle_and_writes_to_user_dirs(tmp_path, monkeypatch):
    monkeypatch.setenv("INTERPLAY_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("INTERPLAY_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.setattr(_paths, "_checkout_roots", lambda: iter(()))  # as if installed
    path = interplay.resolve_experiment("scripted")
    assert _paths.is_bundled(path) and path == _paths.bundle_root() / "experiments/scripted.yaml"
    assert interplay.resolve_experiment("Handshake-H1-v0").name == "Handshake-H1-v0.yaml"
    assert interplay.resolve_experiment("ablations/vanilla").parent.name == "ablations"
    vec = interplay.VecEnv(1, "scripted", SHORT)  # extends: quickstart.yaml -> base.yaml, in the bundle
    cfg = vec.config_yaml()
    assert str(tmp_path / "data" / "runs") in cfg and str(tmp_path / "cache" / "retarget-cache") in cfg
    assert interplay.asset_path("robots/h1/h1.urdf").is_file()
    with pytest.raises(FileNotFoundError, match="quickstart"):
        interplay.resolve_experiment("no_such_preset")


def _run_outside(tmp_path, code):
    """Runs ``code`` in a fresh interpreter in ``tmp_path`` with ``INTERPLAY_ROOT`` unset and
    the user locations under ``tmp_path``; returns the JSON its last line printed."""
    env = {k: v for k, v in os.environ.items() if k != "INTERPLAY_ROOT"}
    env["INTERPLAY_CACHE_DIR"] = str(tmp_path / "cache")
    env["INTERPLAY_DATA_DIR"] = str(tmp_path / "data")
    run = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_presets_found_from_a_temporary_directory(tmp_path):
    code = (
        "import interplay, json;"
        "p = interplay.resolve_experiment('scripted');"
        "e = interplay.parallel_env('scripted', env__episode_s=0.1);"
        "o, _ = e.reset(seed=0);"
        "print(json.dumps({'path': str(p), 'presets': interplay.presets(), 'tasks': interplay.tasks(),"
        " 'agents': sorted(o)}))"
    )
    out = _run_outside(tmp_path, code)
    assert Path(out["path"]).is_file() and out["path"].endswith("scripted.yaml")
    assert "quickstart" in out["presets"] and "Dance-H1-v0" in out["tasks"]
    assert out["agents"] == ["humanoid_0", "humanoid_1"]


def test_grids_by_name_from_a_temporary_directory(tmp_path):
    code = (
        "import interplay, json;"
        "from interplay import cli, _paths;"
        "_paths._checkout_roots = lambda: iter(());"  # as if installed (not an editable checkout)
        "spec = interplay.grid_cells('table1');"
        "print(json.dumps({'grids': interplay.grids(), 'path': str(interplay.resolve_grid('table1')),"
        " 'cells': spec['cells'], 'args': cli._resolve_names(['grid', 'table1', '--dry-run']),"
        " 'dry_run': cli.main(['grid', 'table1', '--dry-run'])}))"
    )
    out = _run_outside(tmp_path, code)
    assert {"table1", "table3", "benchmark"} <= set(out["grids"])
    bundle = tmp_path / "cache"
    assert Path(out["path"]).is_relative_to(bundle.resolve()) and out["path"].endswith("grids/table1.yaml")
    assert len(out["cells"]) == 9  # 3 experiments x 3 seeds
    runs = f"run.output_dir={json.dumps(str(tmp_path / 'data' / 'runs'))}"
    for cell in out["cells"]:
        assert Path(cell["experiment"]).resolve().is_relative_to(bundle.resolve())
        assert cell["overrides"][0] == runs and cell["overrides"][-1] == f"run.seeds=[{cell['seed']}]"
    args = out["args"]
    assert args[1] == out["path"] and args[2] == "--set" and args[3].startswith("set=") and args[-1] == "--dry-run"
    assert out["dry_run"] == 0
    with pytest.raises(FileNotFoundError, match="table1"):
        interplay.resolve_grid("no_such_grid")


def test_a_bundled_grid_that_names_its_own_output_folder_writes_under_the_user_runs(tmp_path):
    # table1-small sets run.output_dir=runs/reproduction-small (relative to a checkout's root):
    # outside a checkout that folder is taken inside interplay.data_dir(), not the working
    # directory.
    code = (
        "import interplay, json;"
        "from interplay import _paths;"
        "_paths._checkout_roots = lambda: iter(());"
        "print(json.dumps(interplay.grid_cells('table1-small')['cells']))"
    )
    cells = _run_outside(tmp_path, code)
    want = f"run.output_dir={json.dumps(str(tmp_path / 'data' / 'runs' / 'reproduction-small'))}"
    for cell in cells:
        dirs = [o for o in cell["overrides"] if o.startswith("run.output_dir=")]
        assert dirs[-1] == want, dirs


# ---------------------------------------------------------------- TensorBoard


def _read_events(path):
    """Reads a tfevents file, checking every masked CRC-32C; returns the raw records."""
    data, records, pos = path.read_bytes(), [], 0
    while pos < len(data):
        header = data[pos : pos + 8]
        (n,) = struct.unpack("<Q", header)
        assert struct.unpack("<I", data[pos + 8 : pos + 12])[0] == tb._masked_crc(header)
        body = data[pos + 12 : pos + 12 + n]
        assert struct.unpack("<I", data[pos + 12 + n : pos + 16 + n])[0] == tb._masked_crc(body)
        records.append(body)
        pos += 16 + n
    return records


def test_crc32c_matches_the_standard_check_value():
    assert tb._crc32c(b"123456789") == 0xE3069283


def test_tensorboard_events_from_metrics_jsonl(tmp_path):
    rows = [
        {"iteration": 1, "charts/global_step": 100, "charts/episodic_return": 1.5, "losses/approx_kl": 0.01},
        {"iteration": 2, "charts/global_step": 200, "charts/episodic_return": 2.5, "note": "text is skipped"},
    ]
    (tmp_path / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    path = tb.write_events(tmp_path)
    assert path.parent == tmp_path and path.name.startswith("events.out.tfevents.")
    records = _read_events(path)
    assert b"brain.Event:2" in records[0]
    assert len(records) == 1 + 2
    assert b"charts/episodic_return" in records[1] and b"losses/approx_kl" in records[1]
    assert struct.pack("<f", 2.5) in records[2] and b"note" not in records[2]
    parsed = tb.read_scalars(path)
    assert parsed["charts/episodic_return"] == [(100, 1.5), (200, 2.5)]
    assert tb.write_events(tmp_path) == path  # rewritten in place, not duplicated
    assert len(list(tmp_path.glob("events.out.tfevents.*"))) == 1


def test_console_script_takes_preset_names(tmp_path, monkeypatch):
    from interplay import cli

    monkeypatch.setenv("INTERPLAY_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("INTERPLAY_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.setattr(_paths, "_checkout_roots", lambda: iter(()))  # as if installed
    args = cli._resolve_names(["train", "scripted", "--set", "run.iterations=1"])
    assert args[1] == str(_paths.bundle_root() / "experiments/scripted.yaml")
    assert args[2] == "--set" and "run.output_dir=" in args[3] and args[-1] == "run.iterations=1"
    assert cli.main(["config", "check", "Handshake-H1-v0"]) == 0
    assert cli._resolve_names(["eval", "scripted"]) == ["eval", "scripted"]  # a run dir, not a preset
