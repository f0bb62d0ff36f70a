"""The command lines as a user meets them: clear one-line errors that leave nothing behind,
worker pools that cannot deadlock, output that keeps its units, courses walked in full, and
training progress that says what will run."""

from __future__ import annotations

import io
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import yaml

import evaluate
import train
from agents import evaluation
from agents.harness.workers import START_METHOD, process_pool

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _tiny_config(path: pathlib.Path) -> pathlib.Path:
    raw = yaml.safe_load((ROOT / "agents" / "configs" / "ppo.yml").read_text())
    raw["BipedSlope-v0"].update(n_envs=1, n_steps=64, batch_size=32, n_epochs=1,
                                env_kwargs={"slope_set": "train"})
    path.write_text(yaml.safe_dump(raw))
    return path


# --- bad input: one line on stderr, exit code 2, no run folder --------------------------------
@pytest.mark.parametrize("extra, words", [
    (["--config", "agents/nope.yml"], "no such config file"),
    (["--eval-set", "valx"], "model selection walks val or val_changing"),
    (["--eval-set", "final"], "never walked in training"),
    (["--eval-set", "val", "--eval-set", "train"], "model selection walks"),
    (["--eval-set", "val", "--eval-set", "val"], "name a suite twice"),
    (["--action-offset", "models/nope.json"], "no such gains file"),
])
def test_train_bad_input_is_one_line_and_leaves_no_folder(tmp_path, capsys, extra, words):
    out = tmp_path / "run"
    assert train.main(["--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and words in err[0], err
    assert not out.exists()


def test_train_unknown_hyperparameter_is_one_line(tmp_path, capsys):
    raw = yaml.safe_load((ROOT / "agents" / "configs" / "ppo.yml").read_text())
    raw["BipedSlope-v0"]["n_stepz"] = 64
    cfg = tmp_path / "typo.yml"
    cfg.write_text(yaml.safe_dump(raw))
    assert train.main(["--out", str(tmp_path / "run"), "--config", str(cfg)]) == 2
    assert "unknown PPO hyperparameter(s) n_stepz" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("terrain", ["0.3:abc", "0.3", "0.5:3,0.4:2", "0.3:80"])
def test_evaluate_malformed_terrain_is_one_line(tmp_path, capsys, terrain):
    out = tmp_path / "res"
    assert evaluate.main(["--terrain", terrain, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:"), err
    assert not out.exists()


def test_video_without_opengl_says_what_to_set(tmp_path):
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")}
    res = subprocess.run([sys.executable, "evaluate.py", "--video", "--out", str(tmp_path / "r")],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 2, res.stderr[-2000:]
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "MUJOCO_GL=egl" in lines[0]
    assert not (tmp_path / "r").exists()


# --- worker processes ----------------------------------------------------------------------
def test_pools_never_fork():
    assert START_METHOD in ("forkserver", "spawn")
    with process_pool(1) as ex:
        assert ex._mp_context.get_start_method() == START_METHOD


@pytest.mark.slow
def test_evaluate_with_two_workers_and_two_sb3_models_finishes(tmp_path):
    """The shape that can deadlock a forked pool: the parent loads SB3 models (torch threads
    running), then starts the worker pool."""
    out = tmp_path / "res"
    cmd = [sys.executable, "evaluate.py", "--policy", "models/ppo", "--policy",
           "models/ppo_seeds/s0", "--policy", "baseline", "--slope-set", "flat", "--exact",
           "--episodes", "2", "--steps", "2", "--workers", "2", "--no-plots", "--out", str(out)]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    rows = json.loads((out / "results.json").read_text())
    assert [r["episodes"] for r in rows] == [2, 2, 2]


# --- what evaluate writes and prints -------------------------------------------------------
@pytest.fixture(scope="module")
def short_eval(tmp_path_factory):
    """The baseline on a custom ground over a 3-step course, with plots."""
    out = tmp_path_factory.mktemp("short")
    buf_out, buf_err = io.StringIO(), io.StringIO()
    import contextlib

    with contextlib.redirect_stdout(buf_out), contextlib.redirect_stderr(buf_err):
        rc = evaluate.main(["--terrain", "0.25:-4,0.6:5", "--steps", "3", "--episodes", "2",
                            "--seed", "3", "--out", str(out)])
    assert rc == 0
    return out, buf_out.getvalue(), buf_err.getvalue()


def test_steps_sets_the_course_and_unreached_ground_is_named(short_eval):
    out, _, err = short_eval
    episodes = json.loads((out / "episodes.json").read_text())
    assert all(e["steps"] == 3 and e["success"] for e in episodes)
    assert all(e["conditions"]["course_steps"] == 3 for e in episodes)
    # 3 steps reach about 0.3 m: the +5 deg segment from 0.6 m is never walked, and said so
    assert "the 5 deg segment from 0.6 m starts beyond" in err and "--steps 9" in err
    assert "-4 deg segment" not in err


def test_results_files_manifest_and_the_wrote_line(short_eval):
    out, stdout, _ = short_eval
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["seed"] == 3 and "--steps" in manifest["argv"]
    assert manifest["versions"]["mujoco"] and manifest["date_utc"]
    for name in ("results.json", "results.csv", "results.md", "episodes.json", "manifest.json",
                 "comparison.png", "stick_baseline.png"):
        assert (out / name).exists() and name in manifest["files"], name
        assert name in stdout.replace("\n", ""), name  # the "wrote ..." line names it
    import csv

    rows = list(csv.DictReader(io.StringIO((out / "results.csv").read_text())))
    result = json.loads((out / "results.json").read_text())[0]
    assert "success_ci95" not in rows[0]  # the old, always-empty column
    assert float(rows[0]["success_ci95_low"]) == pytest.approx(result["success_ci95"][0])
    assert float(rows[0]["distance_m_ci95"]) == pytest.approx(result["distance_m_ci95"])
    assert float(rows[0]["cog_rms_m"]) == pytest.approx(result["cog_rms_m"])


def test_console_table_keeps_its_units():
    from rich.console import Console

    from agents.harness.report import console_table

    row = {"policy": "p", "slope_set": "s", "episodes": 1, "success_rate": 1.0,
           "success_ci95": [0.2, 1.0], "distance_m": 0.97, "slope_error_deg": 0.1,
           "cog_rms_m": 0.0099, "torso_rms_deg": 0.6, "energy_j": 180.0}
    buf = io.StringIO()
    Console(file=buf, width=250).print(console_table([row], "t [x]"))
    text = buf.getvalue()
    for unit in ("distance [m]", "slope err [deg]", "COG RMS [cm]", "energy [J]", "t [x]"):
        assert unit in text, unit
    assert "0.99" in text  # the COG RMS in cm, as its header says


def test_stick_diagram_ground_fill_stays_near_the_ground_in_view():
    from biped_slope_env.plots import stick_diagram
    from biped_slope_env.simulation import EpisodeLog
    from biped_slope_env.terrain import Terrain

    # a robot near x = 0 over a ground that drops 1.7 m far beyond the plotted range
    sticks = [np.column_stack([np.linspace(-0.1, 0.3, 12), np.linspace(0.0, 0.5, 12)])]
    fig = stick_diagram(EpisodeLog(t=[0.0], sticks=sticks), Terrain([(1.1, -20.0)]))
    fill = fig.axes[0].collections[0]
    z_min = min(p.vertices[:, 1].min() for p in fill.get_paths())
    assert z_min > -0.1, z_min


# --- training says what will run -----------------------------------------------------------
def test_train_rounds_up_to_whole_rollouts_and_logs_progress_without_a_terminal(tmp_path,
                                                                                 capsys):
    cfg = _tiny_config(tmp_path / "tiny.yml")
    out = tmp_path / "run"
    assert train.main(["--timesteps", "100", "--n-envs", "1", "--out", str(out), "--config",
                       str(cfg), "--eval-freq", "64", "--eval-episodes", "1",
                       "--log-every-s", "1000"]) == 0
    stdout = capsys.readouterr().out
    assert "running 128 steps (to 128), not 100" in stdout
    # stdout is not a terminal: progress lines, one after each evaluation, with the real total
    lines = [ln for ln in stdout.splitlines() if ln.startswith("steps ")]
    assert lines and all("/128 " in ln for ln in lines), stdout
    assert "eval at 64" in lines[0]
    assert json.loads((out / "summary.json").read_text())["timesteps"] == 128


# --- --condition ---------------------------------------------------------------------------
def test_condition_reaches_the_plant_and_is_recorded(tmp_path):
    """``--condition payload_kg=3``: every episode's spec carries it, and the env made from a
    spec (as benchmark.run_policy_episode makes it) has a 3 kg payload in its MuJoCo model."""
    import gymnasium as gym

    args = evaluate.parse_args(["--slope-set", "mixed", "--episodes", "3", "--condition",
                                "payload_kg=3", "--condition", "step_period_s=1.5"])
    specs = evaluation.build_sets(args)[0][1]
    assert all(s.conditions["payload_kg"] == 3.0 and s.conditions["step_period_s"] == 1.5
               for s in specs)
    assert all("friction" in s.conditions for s in specs)  # the nuisances are kept
    env = gym.make("BipedSlope-v0", **specs[0].conditions)
    env.reset(seed=specs[0].seed, options={"terrain": specs[0].terrain})
    plant = env.unwrapped.sim.plant
    assert plant.model.body_mass[plant.model.body("payload").id] == 3.0
    assert env.unwrapped.sim.walker.params.gait.T_s == 1.5
    env.close()
    out = tmp_path / "res"
    assert evaluate.main(["--slope-set", "flat", "--exact", "--steps", "1", "--no-plots",
                          "--condition", "payload_kg=3", "--out", str(out)]) == 0
    episodes = json.loads((out / "episodes.json").read_text())
    assert episodes[0]["conditions"]["payload_kg"] == 3.0


@pytest.mark.parametrize("item, words", [
    ("payload_kg=30", "payload_kg = 30.0: must lie within [0.0, 10.0]"),
    ("mass=3", "unknown condition 'mass'"),
    ("payload_kg", "expected NAME=VALUE"),
    ("payload_kg=heavy", "is not a number"),
])
def test_bad_condition_is_the_envs_one_line_error(tmp_path, capsys, item, words):
    assert evaluate.main(["--condition", item, "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err


@pytest.mark.slow
def test_ctrl_c_in_evaluate_stops_the_workers_and_says_so_in_one_line(tmp_path):
    """Ctrl-C (SIGINT to the whole foreground process group, workers included) while two
    workers walk episodes, in a process started with SIGINT ignored (a background job, nohup):
    exit code 130, one line on stderr (how many episodes finished, and where they are),
    nothing from the workers; no process is left."""
    import signal
    import time

    out = tmp_path / "res"
    cmd = [sys.executable, "evaluate.py", "--policy", "baseline", "--slope-set", "downhill",
           "--episodes", "40", "--workers", "2", "--no-plots", "--out", str(out)]
    ignore_sigint = lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)  # noqa: E731
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True, preexec_fn=ignore_sigint)
    try:
        deadline = time.time() + 60  # until both workers are up (with the forkserver and the
        while time.time() < deadline:  # resource tracker, five processes), then a little more
            found = subprocess.run(["pgrep", "-s", str(proc.pid)], capture_output=True,
                                   text=True).stdout.split()
            if len(found) >= 5:
                break
            time.sleep(0.2)
        time.sleep(3)
        assert proc.poll() is None
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        lines = [ln for ln in err.splitlines() if ln.strip()
                 and not ln.startswith("biped-slope-env: compiling")]
        assert proc.returncode == 130, err[-2000:]
        assert len(lines) == 1 and lines[0].startswith("interrupted: "), err[-2000:]
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    deadline = time.time() + 20  # the forkserver and the resource tracker follow their parent
    while subprocess.run(["pgrep", "-s", str(proc.pid)], capture_output=True).returncode == 0:
        assert time.time() < deadline, "processes of the run are left"
        time.sleep(0.5)


def test_options_a_fixed_suite_ignores_are_named_and_ignored():
    args = evaluate.parse_args(["--slope-set", "val", "--episodes", "2", "--exact", "--steps",
                                "5"])
    assert evaluation.fixed_suite_warnings(args) == [
        "warning: --episodes, --exact, --steps do not apply to the fixed suite val: it walks "
        "its 150 episodes as defined"]
    (name, specs), = evaluation.build_sets(args)
    assert len(specs) == 150 and {s.conditions["course_steps"] for s in specs} == {14}
    assert evaluation.fixed_suite_warnings(evaluate.parse_args(["--slope-set", "val"])) == []


def test_the_final_suite_is_walked_only_by_final_policies(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        evaluate.parse_args(["--slope-set", "final", "--out", str(tmp_path / "r")])
    assert e.value.code == 2
    assert "final is walked once, by final policies: pass --final" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
    assert evaluate.parse_args(["--slope-set", "final", "--final"]).final


def test_each_policy_walks_the_final_suite_once_by_the_fingerprint_of_its_files(
        tmp_path, monkeypatch, capsys):
    """A complete walk goes into the ledger; the same policy again, even as a copy under
    another name, is refused in one line before any episode runs; a changed one is another
    policy. A twin of the held-out design (other seeds) stands in for the suite here, so
    that no test walks the suite itself."""
    from agents.policies import load_policy
    from biped_slope_env.benchmark.stratified import heldout_suite

    twin = heldout_suite(seed=59_000)[:2]  # one episode as its two nuisance variants
    real_suite = evaluation.suite
    monkeypatch.setattr(evaluation, "suite", lambda name, *a, **k: twin if name == "final"
                        else real_suite(name, *a, **k))
    gains = tmp_path / "a.json"
    gains.write_text(json.dumps({"action": [0.1, 0, 0, 0, 0, 0]}))
    ledger = tmp_path / "ledger.json"
    common = ["--slope-set", "final", "--final", "--no-plots", "--ledger", str(ledger)]
    assert evaluate.main(["--policy", f"constant:{gains}", "--out", str(tmp_path / "r1"),
                          *common]) == 0
    (walk,) = json.loads(ledger.read_text())
    episodes = json.loads((tmp_path / "r1" / "episodes.json").read_text())
    assert walk["status"] == "complete" and walk["policy"] == "constant:a.json"
    assert (walk["episodes"], walk["successes"]) == (2, sum(e["success"] for e in episodes))
    kept = json.loads((tmp_path / "heldout_outcomes.json").read_text())  # in the tree too
    assert [(r["policy"], r["seed"], r["group"], r["success"]) for r in kept] == [
        (e["policy"], e["seed"], e["group"], e["success"]) for e in episodes]
    capsys.readouterr()

    copy = tmp_path / "b.json"
    copy.write_text(gains.read_text())
    assert evaluate.main(["--policy", "baseline", "--policy", f"constant:{copy}",
                          "--out", str(tmp_path / "r2"), *common]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: --policy constant:{copy} (constant:b.json) walked final on")
    assert "as constant:a.json" in err and "\n" not in err
    assert not (tmp_path / "r2").exists() and len(json.loads(ledger.read_text())) == 1

    copy.write_text(json.dumps({"action": [0.2, 0, 0, 0, 0, 0]}))
    load_policy.cache_clear()  # a process loads each spec once; this one changed in between
    assert evaluate.main(["--policy", f"constant:{copy}", "--out", str(tmp_path / "r3"),
                          *common]) == 0
    assert [w["policy"] for w in json.loads(ledger.read_text())] == ["constant:a.json",
                                                                      "constant:b.json"]
    kept = json.loads((tmp_path / "heldout_outcomes.json").read_text())
    assert [r["policy"] for r in kept] == ["constant:a.json"] * 2 + ["constant:b.json"] * 2

    gains.write_text(json.dumps({"action": [0.3, 0, 0, 0, 0, 0]}))  # another policy, one name
    load_policy.cache_clear()
    assert evaluate.main(["--policy", f"constant:{gains}", "--out", str(tmp_path / "r4"),
                          *common]) == 2
    err = capsys.readouterr().err.strip()
    assert "keeps outcomes of a policy named constant:a.json already" in err and "\n" not in err
    assert not (tmp_path / "r4").exists()


def test_a_final_walk_is_in_the_ledger_from_its_first_episode(tmp_path, monkeypatch):
    """While it runs, a walk is entered as started, with the commit that runs it; a walk cut
    off where no handler runs (here an error out of the workers, as a killed machine would
    leave it) stays on record as started and does not block walking the policy; a finished
    walk replaces its started entry, keeping the start's date and commit."""
    from biped_slope_env.benchmark.stratified import heldout_suite

    twin = heldout_suite(seed=59_000)[:2]
    real_suite, real_map = evaluation.suite, evaluation.map_jobs
    monkeypatch.setattr(evaluation, "suite", lambda name, *a, **k: twin if name == "final"
                        else real_suite(name, *a, **k))
    monkeypatch.setattr(evaluation, "git_commit", lambda: "abc123")
    gains = tmp_path / "a.json"
    gains.write_text(json.dumps({"action": [0.1, 0, 0, 0, 0, 0]}))
    ledger = tmp_path / "ledger.json"
    args = ["--policy", f"constant:{gains}", "--slope-set", "final", "--final", "--no-plots",
            "--ledger", str(ledger)]
    seen = []

    def cut_off(*a, **k):
        seen.append(json.loads(ledger.read_text()))
        raise OSError("the machine went away")

    monkeypatch.setattr(evaluation, "map_jobs", cut_off)
    with pytest.raises(OSError):
        evaluate.main([*args, "--out", str(tmp_path / "r1")])
    (during,) = seen[0]
    assert (during["status"], during["episodes"], during["commit"]) == ("started", 0, "abc123")
    assert json.loads(ledger.read_text()) == seen[0]  # cut off: it began, nothing ended

    def walk(*a, **k):
        seen.append(json.loads(ledger.read_text()))
        monkeypatch.setattr(evaluation, "git_commit", lambda: "def456")  # committed meanwhile
        return real_map(*a, **k)

    monkeypatch.setattr(evaluation, "map_jobs", walk)
    assert evaluate.main([*args, "--out", str(tmp_path / "r2")]) == 0
    assert [w["status"] for w in seen[1]] == ["started", "started"]
    cut, done = json.loads(ledger.read_text())
    assert cut == during
    assert (done["status"], done["episodes"], done["commit"]) == ("complete", 2, "abc123")
    assert done["started"] == seen[1][1]["started"] and done["out"] == str(tmp_path / "r2")


def test_evaluate_in_a_log_file_says_how_far_it_is(capsys):
    """Without a terminal the bar would be silent for the whole walk: a line instead."""
    from agents.harness.workers import LineProgress

    bar = LineProgress(4, "episodes", every_s=0.0)
    for _ in range(4):
        bar.update()
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("episodes 1/4 (25%)") and "min left" in lines[0]
    assert len(lines) == 3  # none once the walk is done: the results say that


def _interrupt_after(monkeypatch, n):
    """``evaluation.run_job`` raising Ctrl-C at its ``n``-th call (one worker: in this process)."""
    real, calls = evaluation.run_job, []

    def job(args):
        calls.append(1)
        if len(calls) == n:
            raise KeyboardInterrupt
        return real(args)

    monkeypatch.setattr(evaluation, "run_job", job)
    return lambda: monkeypatch.setattr(evaluation, "run_job", real)


@pytest.mark.slow
def test_an_interrupted_walk_resumes_to_the_uninterrupted_result(tmp_path, monkeypatch, capsys):
    """Interrupted after 4 of 8 episodes, then resumed: the same per-episode records and
    results as a walk never interrupted (the plotted first episodes included), only the
    episodes left run; another command is refused in one line."""
    gains = tmp_path / "a.json"
    gains.write_text(json.dumps({"action": [0.1, 0, 0, 0, 0, 0]}))
    args = ["--policy", "baseline", "--policy", f"constant:{gains}", "--slope-set", "downhill",
            "--episodes", "4", "--steps", "3", "--no-plots"]
    assert evaluate.main([*args, "--out", str(tmp_path / "whole")]) == 0
    restore = _interrupt_after(monkeypatch, 5)
    assert evaluate.main([*args, "--out", str(tmp_path / "cut")]) == 130
    restore()
    assert "4 of 8 episodes done" in capsys.readouterr().err
    assert evaluate.main([*args, "--episodes", "3", "--out", str(tmp_path / "cut"),
                          "--resume"]) == 2
    assert "is another walk" in capsys.readouterr().err
    ran = []
    real = evaluation.run_job
    monkeypatch.setattr(evaluation, "run_job", lambda a: ran.append(a) or real(a))
    assert evaluate.main([*args, "--out", str(tmp_path / "cut"), "--resume"]) == 0
    assert len(ran) == 4 and "resuming: 4 of 8 episodes done" in capsys.readouterr().err
    assert not (tmp_path / "cut" / "episodes.partial.json").exists()  # nothing left to resume
    whole, cut = (json.loads((tmp_path / d / "episodes.json").read_text())
                  for d in ("whole", "cut"))
    assert cut == whole
    assert (tmp_path / "cut" / "results.json").read_text() == (
        tmp_path / "whole" / "results.json").read_text()
    assert evaluate.main([*args, "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "no interrupted walk" in capsys.readouterr().err


def test_a_resumed_final_walk_is_recorded_as_resumed(tmp_path, monkeypatch, capsys):
    from biped_slope_env.benchmark.stratified import heldout_suite

    twin = heldout_suite(seed=59_000)[:4]  # the twin of heldout stands in for it
    real_suite = evaluation.suite
    monkeypatch.setattr(evaluation, "suite", lambda name, *a, **k: twin if name == "final"
                        else real_suite(name, *a, **k))
    ledger = tmp_path / "ledger.json"
    args = ["--policy", "baseline", "--slope-set", "final", "--final", "--no-plots",
            "--ledger", str(ledger), "--out", str(tmp_path / "r")]
    restore = _interrupt_after(monkeypatch, 3)
    assert evaluate.main(args) == 130
    restore()
    (cut,) = json.loads(ledger.read_text())
    assert (cut["status"], cut["episodes"]) == ("interrupted", 2)
    assert evaluate.main([*args, "--resume"]) == 0
    first, resumed = json.loads(ledger.read_text())
    assert first == cut
    assert (resumed["status"], resumed["episodes"]) == ("complete", 4)
    assert resumed["resumed_from"] == cut["started"]


@pytest.mark.slow
def test_a_video_is_written_without_warnings(tmp_path):
    res = subprocess.run([sys.executable, "evaluate.py", "--policy", "baseline", "--episodes",
                          "1", "--steps", "1", "--video", "--no-plots", "--out",
                          str(tmp_path / "r")], cwd=ROOT, capture_output=True, text=True,
                         env={**os.environ, "MUJOCO_GL": "egl"}, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert (tmp_path / "r" / "episode.mp4").stat().st_size > 1000
    said = [ln for ln in (res.stdout + res.stderr).splitlines()
            if "warning" in ln.lower() or "resizing" in ln.lower()]
    assert not said, said


def test_a_yaml_error_names_its_line_and_column(tmp_path):
    from agents.training.config import load_config

    path = tmp_path / "bad.yml"
    path.write_text("BipedSlope-v0:\n  n_envs: 2\n  policy: [MlpPolicy\n")
    with pytest.raises(ValueError, match=r"bad.yml: not valid YAML: line 4, column 1: "):
        load_config(path)


def test_the_paired_table_reads_first_policy_minus_each_other():
    from agents.harness.report import add_paired, paired_table

    def rows(policy, wins):
        return {"policy": policy, "slope_set": "s",
                "records": [{"seed": i, "success": w} for i, w in enumerate(wins)]}

    table = [rows("learned", [True] * 8), rows("hand", [True] * 2 + [False] * 6)]
    add_paired(table)
    (line,) = [ln for ln in paired_table(table).splitlines() if ln.startswith("| s |")]
    assert line.startswith("| s | hand | 6 | 0 | +0.750 [")  # learned won 6, minus hand: +
    assert "over the 1 comparison of" in paired_table(table)
