"""The benchmark and the sweeps on a real Ray cluster: two nodes started on this machine.

The cluster is two ``ray start --block`` processes on loopback (a head and a second node, one
CPU each). ``evaluate.py --address`` must give the episodes ``--workers 2`` gives, one for one,
and ``sweep.py --address`` the trials ``train.py`` trains here; every Ray process the test started
is stopped whatever happens (``--block`` stops its node's processes when it is terminated; the
process groups are killed after that).
"""

from __future__ import annotations

import json
import os
import pathlib
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import pytest
import yaml

ray = pytest.importorskip("ray")

import evaluate  # noqa: E402
import sweep  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
# a command of their own (the README's cluster tests, in one process): they share one cluster
pytestmark = [pytest.mark.cluster, pytest.mark.slow]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ray_cli() -> str:
    return str(pathlib.Path(sys.executable).with_name("ray"))


@pytest.fixture(scope="module")
def two_nodes():
    """The address of a two-node Ray cluster on loopback, stopped at the end."""
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # Ray's socket paths must stay short
    port = _free_port()
    common = ["--block", "--node-ip-address=127.0.0.1", "--num-cpus=1",
              "--disable-usage-stats"]
    procs = []
    # Ray 2.61 and later authenticate every cluster by a shared token: one for this cluster,
    # given to its nodes and to this process (ray.init, and the commands the tests start)
    saved = {k: os.environ.get(k) for k in ("RAY_AUTH_TOKEN", "RAY_USAGE_STATS_ENABLED",
                                            "RAY_TMPDIR")}
    # and every Ray process of the test (nodes, driver, workers) writes into ``temp`` alone
    os.environ.update(RAY_AUTH_TOKEN=secrets.token_hex(32), RAY_USAGE_STATS_ENABLED="0",
                      RAY_TMPDIR=temp)
    before = set(pathlib.Path(tempfile.gettempdir()).iterdir())
    env = dict(os.environ)
    try:
        procs.append(subprocess.Popen(
            [_ray_cli(), "start", "--head", f"--port={port}", "--include-dashboard=false",
             f"--temp-dir={temp}", *common], start_new_session=True, env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = f"127.0.0.1:{port}"
        _wait_for(lambda: _connects(port), 60, "the head node")
        procs.append(subprocess.Popen(
            [_ray_cli(), "start", f"--address={address}", *common], start_new_session=True,
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        ray.init(address=address, include_dashboard=False, log_to_driver=False,
                 runtime_env={"working_dir": str(ROOT), "excludes": evaluate_excludes()})
        _wait_for(lambda: sum(n["Alive"] for n in ray.nodes()) == 2, 60, "the second node")
        yield address
    finally:
        if ray.is_initialized():
            ray.shutdown()
        for p in procs:
            if p.poll() is None:
                p.terminate()  # ray start --block stops its node's processes
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                pass
            try:
                os.killpg(p.pid, signal.SIGKILL)  # and anything of its group left behind
            except ProcessLookupError:
                pass
        shutil.rmtree(temp, ignore_errors=True)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    left = [str(p) for p in set(pathlib.Path(tempfile.gettempdir()).iterdir()) - before
            if p.name.startswith(("ray", "session_"))]  # Ray's (pymp-* go with this process)
    assert not left, f"the cluster left {sorted(left)} in /tmp"


def evaluate_excludes() -> list[str]:
    from agents.harness.workers import RAY_EXCLUDES

    return RAY_EXCLUDES


def _connects(port: int) -> bool:
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


def _wait_for(ok, timeout_s: float, what: str) -> None:
    deadline = time.time() + timeout_s
    while not ok():
        if time.time() > deadline:
            raise TimeoutError(f"{what} did not come up in {timeout_s} s")
        time.sleep(0.5)


def test_the_benchmark_on_the_cluster_is_the_local_one_episode_for_episode(two_nodes, tmp_path):
    common = ["--policy", "baseline", "--policy", "constant:models/contenders/constant_strat.json",
              "--slope-set", "hard", "--episodes", "3", "--steps", "4", "--no-plots"]
    assert evaluate.main([*common, "--workers", "2", "--out", str(tmp_path / "local")]) == 0
    assert evaluate.main([*common, "--address", two_nodes, "--out", str(tmp_path / "ray")]) == 0
    local, remote = (json.loads((tmp_path / d / "episodes.json").read_text())
                     for d in ("local", "ray"))
    assert len(local) == 6 and local == remote
    ran_on = json.loads((tmp_path / "ray" / "manifest.json").read_text())["ran_on"]
    assert ran_on["address"] == two_nodes and ran_on["nodes"] == 2 and ran_on["cpus"] == 2
    assert "machine" in json.loads((tmp_path / "local" / "manifest.json").read_text())["ran_on"]


def test_a_sweep_on_the_cluster_trains_the_trials_train_py_trains_here(two_nodes, tmp_path):
    """Two trials on the cluster, each the run ``train.py`` makes here with the trial's seed:
    the same steps and the same evaluations, to the last digit; gathered and walked."""
    import numpy as np

    import train

    raw = yaml.safe_load((ROOT / "agents" / "configs" / "ppo.yml").read_text())
    raw["BipedSlope-v0"].update(n_envs=1, n_steps=64, batch_size=32, n_epochs=1,
                                env_kwargs={"slope_set": "train"})
    cfg = tmp_path / "tiny.yml"
    cfg.write_text(yaml.safe_dump(raw))
    common = ["--timesteps", "128", "--eval-freq", "64", "--eval-episodes", "1",
              "--checkpoint-freq", "64"]
    out = tmp_path / "ray"
    assert sweep.main(["--config", str(cfg), "--seeds", "0-1", *common, "--address", two_nodes,
                       "--out", str(out)]) == 0
    rows = json.loads((out / "sweep.json").read_text())
    assert [r["trial"] for r in rows] == ["s0", "s1"]
    for seed, r in enumerate(rows):
        assert r["timesteps"] == 128 and r["evaluations"] == 2
        here = tmp_path / f"here_s{seed}"
        assert train.main(["--config", str(out / f"s{seed}.yml"), "--seed", str(seed),
                           "--n-envs", "1", "--out", str(here), "--no-progress", *common]) == 0
        with np.load(here / "evaluations.npz") as a, \
                np.load(pathlib.Path(r["run_dir"]) / "evaluations.npz") as b:
            assert np.array_equal(a["results"], b["results"])
            assert np.array_equal(a["timesteps"], b["timesteps"])
    assert (out / "sweep.csv").read_text().startswith("trial,seed")
    res = tmp_path / "res"  # every trial's best model, walked as evaluate.py walks a run
    assert evaluate.main(["--policy", f"sweep:{out}", "--slope-set", "paper", "--episodes", "1",
                          "--steps", "1", "--no-plots", "--out", str(res)]) == 0
    names = sorted({r["policy"] for r in json.loads((res / "episodes.json").read_text())})
    assert len(names) == 2 and "s0" in names[0] and "s1" in names[1]
