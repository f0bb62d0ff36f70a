"""Where a training run's time goes: the environment alone against each learner, in one run.

    python benchmarks/bench_train.py [--decisions 3000] [--env-decisions 500] [--out F.json]

Measured one after the other in this process, each on one env (the shipped recipe's):

- ``environment alone``: the recipe's training env (its episode draws, the residual's base and
  cost) stepped with the zero residual, through the same vectorised wrapper a learner uses;
- ``PPO`` (``agents/configs/ppo_residual.yml``) and ``SAC`` (``agents/configs/sac_residual.yml``):
  ``train.py`` for ``--decisions`` decisions, selection included at the config's own rate
  (one evaluation at the end of ``--decisions`` = the config's ``eval_freq``).

For each: decisions/s and control ticks/s, and the shares of the wall time spent in the
simulation, the learner's updates, the evaluations and the rest (forward passes, buffers,
normalisation, callbacks), from ``train.py``'s own ``time_shares``. The learner's share is
everything but the training envs' simulation.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]  # the configs named below

LEARNERS = {"PPO": "agents/configs/ppo_residual.yml", "SAC": "agents/configs/sac_residual.yml"}


def env_alone(config: str, decisions: int, seed: int = 0) -> dict:
    import numpy as np

    from agents.training.config import load_config
    from agents.training.envs import make_vec_env

    cfg = load_config(ROOT / config)
    venv = make_vec_env(cfg["env_kwargs"], 1, seed, env_wrapper=cfg["env_wrapper"],
                        base_path=cfg["action_offset"], learning_wrapper=cfg["learning_wrapper"])
    venv.reset()
    ticks0 = venv.get_attr("sim_ticks")[0]
    zero = np.zeros((1, 6), np.float32)
    t0 = time.perf_counter()
    for _ in range(decisions):
        venv.step(zero)
    wall = time.perf_counter() - t0
    sim = venv.get_attr("sim_seconds")[0]
    ticks = venv.get_attr("sim_ticks")[0] - ticks0
    venv.close()
    return dict(decisions=decisions, wall_s=wall, sim_s=sim, env_s=sim, update_s=0.0, eval_s=0.0,
                glue_s=wall - sim, ticks=ticks, learner_share=0.0)


def learner(config: str, decisions: int, seed: int = 0) -> dict:
    from agents.training.run import TrainArgs, train

    with tempfile.TemporaryDirectory() as d:
        out = pathlib.Path(d) / "run"
        rc = train(TrainArgs(out=str(out), config=str(ROOT / config), seed=seed,
                             timesteps=decisions, eval_freq=decisions,
                             checkpoint_freq=10 * decisions, progress=False))
        if rc != 0:
            raise SystemExit(f"train.py exited with {rc} for {config}")
        return json.loads((out / "summary.json").read_text())["time_shares"]


def table(rows: dict[str, dict]) -> str:
    head = ("| run | decisions | decisions/s | ticks/s | simulation | updates | evaluations "
            "| the rest | learner's share |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    lines = [head]
    for name, r in rows.items():
        wall = r["wall_s"]

        def pct(v, wall=wall):
            return f"{100 * v / wall:.1f}%"

        lines.append(f"| {name} | {r['decisions']:,} | {r['decisions'] / wall:.1f} | "
                     f"{r['ticks'] / wall:,.0f} | {pct(r['sim_s'])} | "
                     f"{pct(r['update_s'])} | "
                     f"{pct(r['eval_s'])} | {pct(r['glue_s'])} | "
                     f"**{100 * r['learner_share']:.1f}%** |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--decisions", type=int, default=3000,
                    help="decisions per learner run (default: %(default)s, the recipe's "
                         "eval_freq: one evaluation at the end)")
    ap.add_argument("--env-decisions", type=int, default=500,
                    help="decisions of the environment alone (default: %(default)s)")
    ap.add_argument("--learner", action="append", choices=list(LEARNERS), default=None,
                    help="which learners (repeatable; default: all)")
    ap.add_argument("--out", default=None, help="also write the rows as JSON here")
    args = ap.parse_args(argv)
    rows = {"environment alone": env_alone(LEARNERS["PPO"], args.env_decisions)}
    for name in args.learner or list(LEARNERS):
        rows[name] = learner(LEARNERS[name], args.decisions)
        for key in ("decisions", "ticks"):
            rows[name].setdefault(key, 0)
    print(table(rows))
    if args.out:
        pathlib.Path(args.out).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
