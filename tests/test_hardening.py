"""Bad input fails loudly and precisely; faults end episodes cleanly; interrupted work is kept."""

import hashlib
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import biped_slope_env  # noqa: F401
from biped_slope_env.params import Params, RobotParams

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture()
def env():
    e = gym.make("BipedSlope-v0")
    e.reset(seed=0)
    yield e
    e.close()


@pytest.mark.parametrize("bad, match", [
    ([0, 0, np.nan, 0, 0, 0], r"action\[2\] \(k3\)"),
    ([0, 0, 0, 0, 0, np.inf], r"action\[5\] \(omega_ref_rad_s\)"),
    ([0, 0, 0], r"shape \(6,\)"),
    (np.zeros((2, 6)), r"shape \(6,\)"),
    (np.array(["a"] * 6), "real numbers"),
])
def test_bad_actions_are_named_errors(env, bad, match):
    with pytest.raises(ValueError, match=match):
        env.step(np.asarray(bad))


def test_out_of_range_actions_are_clipped_and_counted(env):
    _, _, _, _, info = env.step(np.array([5, -5, 0.5, 0, 0, 1.0], np.float32))
    assert info["actions_clipped"] == 2
    assert info["gains"]["k1"] == pytest.approx(4 * 20.0)  # clipped to +1


@pytest.mark.parametrize("kwargs, match", [
    ({"bogus": 1}, "unknown argument"),
    ({"step_period_s": -1.0}, "step_period_s"),
    ({"payload_kg": (5, 1)}, "payload_kg"),
    ({"friction": "high"}, "friction"),
    ({"slope_set": "moon"}, "unknown slope set"),
    ({"decision_period_s": 0.0}, "decision_period_s"),
    ({"reward_weights": {"speed": 1.0}}, "unknown term"),
    ({"train_angle_deg": (10.0, -10.0)}, "train_angle_deg"),
    ({"train_angle_deg": (-20.0, 40.0)}, "train_angle_deg"),
    ({"params": Params(robot=RobotParams(hip_mass_kg=7.2))} | {"course_steps": 0},
     "course_steps"),
])
def test_bad_configuration_fails_at_make(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("BipedSlope-v0", **kwargs)


def test_bad_parameters_and_terrain_fail_before_the_physics(env):
    with pytest.raises(ValueError, match="hip_mass_kg"):
        RobotParams(hip_mass_kg=-1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        env.reset(options={"terrain": [(0.5, 3.0), (0.4, 2.0)]})
    with pytest.raises(ValueError, match="supported range"):
        env.reset(options={"terrain": [(0.3, 80.0)]})
    with pytest.raises(ValueError, match="behind the robot"):
        env.reset(options={"terrain": [(-0.2, 5.0)]})
    with pytest.raises(ValueError, match="pair of numbers"):
        env.reset(options={"terrain": [(0.3, "steep")]})
    with pytest.raises(ValueError, match="friction patch from 0.05 m"):  # under the feet
        env.reset(options={"conditions": {"patch_friction": 0.2, "patch_start_m": 0.05,
                                          "patch_length_m": 0.5}})
    with pytest.raises(ValueError, match="patch_friction"):
        env.reset(options={"conditions": {"patch_friction": -0.2}})


def test_options_and_ranges_name_what_is_wrong(env):
    """A misspelt option raises and lists the keys (it would otherwise walk a random ground);
    a reversed range says it is reversed; a string is not taken for a list of segments."""
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['terain'\]; the keys are "
                                         r"terrain, conditions"):
        env.reset(options={"terain": [(0.22, 7.18)]})
    with pytest.raises(ValueError, match="options\\['conditions'\\]"):
        env.reset(options={"conditions": [("payload_kg", 3.0)]})
    with pytest.raises(ValueError, match="unknown condition 'payload'"):
        env.reset(options={"conditions": {"payload": 3.0}})
    with pytest.raises(ValueError, match=r"reversed \(low 5 > high 0\); give it as \(0, 5\)"):
        gym.make("BipedSlope-v0", payload_kg=(5, 0))
    with pytest.raises(ValueError, match="got the string 'abc'"):
        env.reset(options={"terrain": "abc"})
    with pytest.raises(ValueError, match="unknown argument"):
        gym.make("BipedSlope-v0", terain="paper")


def _inject_nan(e):
    e.unwrapped.sim.plant.data.qvel[4] = np.nan


def test_unstable_simulation_terminates_cleanly_and_resets(env):
    env.step(np.zeros(6, np.float32))
    _inject_nan(env)
    obs, r, term, trunc, info = env.step(np.zeros(6, np.float32))
    assert term and info["sim_unstable"] and info["fallen"]
    assert np.all(np.isfinite(obs)) and np.isfinite(r)
    obs, info = env.reset(seed=1)
    obs, r, term, _, info = env.step(np.zeros(6, np.float32))
    assert not term and not info["sim_unstable"] and np.all(np.isfinite(obs))


def test_a_fault_inside_a_vector_env_does_not_raise():
    venv = gym.make_vec("BipedSlope-v0", num_envs=2, vectorization_mode="sync")
    venv.reset(seed=[0, 1])
    _inject_nan(venv.envs[0])
    obs, r, term, trunc, info = venv.step(np.zeros((2, 6), np.float32))
    assert term[0] and not term[1] and info["sim_unstable"][0]
    obs, *_ = venv.step(np.zeros((2, 6), np.float32))  # autoreset of env 0
    assert np.all(np.isfinite(obs))
    venv.close()


segments = st.lists(
    st.tuples(st.floats(0.17, 3.0), st.floats(-20.0, 20.0)), max_size=3
).map(lambda segs: sorted({round(x, 3): a for x, a in segs}.items()))
actions = st.lists(st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=6, max_size=6),
                   min_size=1, max_size=25)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(terrain=segments, acts=actions, seed=st.integers(0, 2**16))
def test_fuzz_random_actions_and_terrains(terrain, acts, seed):
    e = gym.make("BipedSlope-v0", decision_period_s=0.2)
    obs, _ = e.reset(seed=seed, options={"terrain": terrain})
    assert e.observation_space.contains(obs)
    for a in acts:
        obs, r, term, trunc, info = e.step(np.asarray(a, np.float32))
        assert obs.shape == e.observation_space.shape and obs.dtype == np.float32
        assert np.all(np.isfinite(obs)) and np.isfinite(r)
        assert all(np.isfinite(v) for k, v in info.items() if isinstance(v, float))
        if term or trunc:
            obs, _ = e.reset(seed=seed + 1)
    e.close()


_EPISODE_HASH = """
import hashlib, numpy as np, gymnasium as gym, biped_slope_env
e = gym.make("BipedSlope-v0", payload_kg=(0, 4), step_period_s=(1.5, 3.0))
obs, _ = e.reset(seed=123)
h = hashlib.sha256(obs.tobytes())
rng = np.random.default_rng(5)
for _ in range(30):
    obs, r, *_ = e.step(rng.uniform(-1, 1, 6).astype(np.float32))
    h.update(obs.tobytes()); h.update(np.float64(r).tobytes())
print(h.hexdigest())
"""


@pytest.mark.slow
def test_same_seed_and_actions_identical_across_processes():
    digests = {subprocess.run([sys.executable, "-c", _EPISODE_HASH], capture_output=True,
                              text=True, check=True).stdout.strip() for _ in range(2)}
    local = {}
    exec(compile(_EPISODE_HASH.replace("print(h.hexdigest())", "out = h.hexdigest()"),
                 "<hash>", "exec"), local)
    assert len(digests) == 1 and digests == {local["out"]}
    assert hashlib.sha256(b"").hexdigest() not in digests


@pytest.mark.slow
def test_interrupted_training_saves_and_resumes_to_the_total(tmp_path):
    """Ctrl-C saves and exits 130, even when the process inherited SIGINT ignored (nohup, some
    CI); so does SIGTERM, sent to the resumed run; --resume --timesteps N then trains to N in
    total: PPO continues from its last whole rollout (the steps of a rollout cut short were
    never learned from). Every child is killed whatever happens here."""
    raw = yaml.safe_load((ROOT / "agents" / "configs" / "ppo.yml").read_text())
    raw["BipedSlope-v0"].update(n_envs=1, n_steps=64, batch_size=32, n_epochs=1,
                                env_kwargs={"slope_set": "train"})
    cfg = tmp_path / "cfg.yml"
    cfg.write_text(yaml.safe_dump(raw))
    out = tmp_path / "run"

    def command(total: int, *extra: str) -> list[str]:
        return [sys.executable, "train.py", "--timesteps", str(total), "--n-envs", "1",
                "--out", str(out), "--config", str(cfg), "--checkpoint-freq", "64",
                "--eval-freq", "100000", "--no-progress", *extra]

    def interrupt(proc, sig, checkpoint: str) -> dict:
        deadline = time.time() + 300
        while not (out / "checkpoints" / checkpoint).exists() \
                and time.time() < deadline and proc.poll() is None:
            time.sleep(0.2)
        time.sleep(0.3)  # into the next rollout, so that it is cut short
        assert proc.poll() is None, proc.stdout.read()[-2000:]
        os.kill(proc.pid, sig)
        output, _ = proc.communicate(timeout=120)
        assert proc.returncode == 130, output[-2000:]
        assert not list(out.glob(".*tmp*"))  # no half-written files left behind
        summary = json.loads((out / "summary.json").read_text())
        assert summary["interrupted"] and (out / "model.zip").exists()
        return summary

    ignore_sigint = lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)  # noqa: E731
    procs = []

    def start(*args, **kwargs):
        proc = subprocess.Popen(*args, cwd=ROOT, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True,
                                **kwargs)
        procs.append(proc)
        return proc

    try:
        first = interrupt(start(command(100000), preexec_fn=ignore_sigint), signal.SIGINT,
                          "model_128_steps.zip")
        assert first["timesteps"] >= 128
        learned = first["timesteps"] - first["timesteps"] % 64
        second = interrupt(start(command(100000, "--resume")), signal.SIGTERM,
                           f"model_{learned + 128}_steps.zip")
        learned = second["timesteps"] - second["timesteps"] % 64
        target = learned + 128
        last = start(command(target, "--resume"))
        text, _ = last.communicate(timeout=600)
        assert last.returncode == 0, text[-2000:]
        if second["timesteps"] % 64:
            assert f"{learned:,} learned from" in text, text
        assert json.loads((out / "summary.json").read_text())["timesteps"] == target
    finally:
        for proc in procs:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


def test_time_shares_add_up_to_the_wall_time_with_two_envs():
    from agents.training.callbacks import shares_text

    none = dict(wall_s=3.0, sim_s=0.0, env_s=0.0, n_envs=1, eval_s=0.0, update_s=0.0,
                glue_s=3.0, rollout_s=0.0, learner_share=1.0)
    assert shares_text(none) == ""  # stopped before its first rollout: it claims nothing
    # two envs, 43 env-seconds of simulation in a run of 31 s: 21.5 s of its wall time
    two = {**none, "wall_s": 31.0, "sim_s": 21.5, "env_s": 43.0, "n_envs": 2, "eval_s": 3.0,
           "update_s": 1.5, "glue_s": 5.0, "rollout_s": 29.0}
    assert shares_text(two) == (
        "; of 31.0 s: simulation 21.5 s (69%), evaluations 3.0 s (10%), updates 1.5 s (5%), "
        "the rest 5.0 s (16%); the simulation is 43.0 env-seconds over 2 envs stepping side "
        "by side")


def _descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (Linux ``/proc/<pid>/task/*/children``)."""
    found, todo = set(), [pid]
    while todo:
        for task in pathlib.Path(f"/proc/{todo.pop()}/task").glob("*/children"):
            try:
                kids = {int(k) for k in task.read_text().split()}
            except OSError:
                continue
            todo += list(kids - found)
            found |= kids
    return found


def test_sigterm_stops_a_pools_workers():
    """A search killed by SIGTERM while ``map_jobs`` runs its pool (a ``nohup`` job stopped by
    ``kill``) raises ``Interrupted`` and leaves no worker behind: none outlives the command."""
    code = ("import sys, time\n"
            "from agents.harness.workers import Interrupted, map_jobs\n"
            "try:\n    map_jobs(time.sleep, [120, 120], workers=2)\n"
            "except Interrupted:\n    sys.exit(130)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, start_new_session=True)
    try:
        deadline = time.time() + 60
        while len(_descendants(proc.pid)) < 3 and time.time() < deadline:  # forkserver + 2
            time.sleep(0.2)
        workers = _descendants(proc.pid)
        assert len(workers) >= 3
        os.kill(proc.pid, signal.SIGTERM)
        assert proc.wait(timeout=30) == 130
        deadline = time.time() + 15
        while time.time() < deadline and any(pathlib.Path(f"/proc/{p}").exists()
                                             for p in workers):
            time.sleep(0.2)
        assert not [p for p in workers if pathlib.Path(f"/proc/{p}").exists()]
    finally:  # the whole session, so that a failing run leaves no worker either
        _kill_session(proc)


def _kill_session(proc) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=30)


def test_a_search_cli_stopped_by_sigterm_says_so_in_one_line():
    """``exit_on_interrupt``, what every search CLI's ``__main__`` returns: SIGTERM anywhere in
    ``main`` (here inside a pool it opened itself, as the pool oracle does) stops the workers
    and ends in one line naming what is kept, exit 130, no traceback."""
    code = ("import sys, time\n"
            "from agents.harness.workers import exit_on_interrupt, process_pool\n"
            "def main():\n"
            "    with process_pool(2) as pool:\n"
            "        list(pool.map(time.sleep, [120, 120]))\n"
            "    return 0\n"
            "sys.exit(exit_on_interrupt(main, 'demo', 'the picks stay'))\n")
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, start_new_session=True,
                            stderr=subprocess.PIPE, text=True)
    try:
        # the forkserver, the resource tracker and both workers: a worker still being spawned
        # when the signal comes would print the spawn's own traceback (a loaded machine)
        deadline = time.time() + 60
        while len(_descendants(proc.pid)) < 4 and time.time() < deadline:
            time.sleep(0.2)
        time.sleep(1.0)  # both workers past their start-up, in time.sleep
        workers = _descendants(proc.pid)
        assert len(workers) >= 4
        os.kill(proc.pid, signal.SIGTERM)
        assert proc.wait(timeout=30) == 130
        err = proc.stderr.read().strip().splitlines()
        assert err == ["demo: interrupted; the picks stay"]
        deadline = time.time() + 15
        while time.time() < deadline and any(pathlib.Path(f"/proc/{p}").exists()
                                             for p in workers):
            time.sleep(0.2)
        assert not [p for p in workers if pathlib.Path(f"/proc/{p}").exists()]
    finally:
        _kill_session(proc)
