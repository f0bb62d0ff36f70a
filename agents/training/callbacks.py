"""The callbacks of a training run: checkpoints, model selection, where the time goes, progress.

- ``atomic_checkpoint_callback``: SB3's ``CheckpointCallback``, each checkpoint written atomically;
- ``success_first_eval_callback``: SB3's ``EvalCallback`` choosing the best model by success
  rate first and mean return second, rewinding a replayed suite before each evaluation so that
  every evaluation walks the same episodes;
- ``time_shares_callback``: wall time in the environments, the evaluations and the learner's
  own updates;
- ``progress_log_callback``: a line every so often where no progress bar is drawn.

Checkpoints and evaluations fall at multiples of their frequency in decisions, a resumed run's
too: SB3 counts a callback's calls from when it was made, so a run resumed at 13,340 decisions
would evaluate at 16,340; ``_calls_since_the_runs_start`` counts them from the run's first
decision instead.
"""

from __future__ import annotations

import time

import numpy as np

from .saving import atomic_save_model, atomic_save_replay_buffer, atomic_save_vecnormalize

__all__ = ["atomic_checkpoint_callback", "success_first_eval_callback", "time_shares_callback",
           "progress_log_callback"]


def _calls_since_the_runs_start(callback) -> None:
    """Set ``callback.n_calls`` to the calls a callback made at decision 0 would have seen by
    now (one per step of all ``n_envs`` envs), so that ``n_calls % freq`` counts decisions."""
    callback.n_calls = callback.model.num_timesteps // callback.training_env.num_envs


def atomic_checkpoint_callback(*args, **kwargs):
    """SB3's CheckpointCallback, writing each checkpoint (model, statistics and an off-policy
    learner's replay buffer) atomically."""
    from stable_baselines3.common.callbacks import CheckpointCallback

    class AtomicCheckpointCallback(CheckpointCallback):
        def _on_training_start(self) -> None:
            _calls_since_the_runs_start(self)

        def _on_step(self) -> bool:
            if self.n_calls % self.save_freq == 0:
                path = self._checkpoint_path(extension="zip")
                atomic_save_model(self.model, path)
                vn = self.model.get_vec_normalize_env()
                if self.save_vecnormalize and vn is not None:
                    atomic_save_vecnormalize(
                        vn, self._checkpoint_path("vecnormalize_", extension="pkl"))
                if self.save_replay_buffer and getattr(self.model, "replay_buffer", None):
                    atomic_save_replay_buffer(self.model, path)
            return True

    return AtomicCheckpointCallback(*args, **kwargs)


def success_first_eval_callback(eval_env, n_eval_episodes: int, eval_freq: int, log_path: str,
                                on_new_best):
    """SB3's ``EvalCallback``, choosing the best model by success rate first, mean return
    second, and rewinding a replayed suite before each evaluation, so that every
    evaluation walks the same episodes. ``on_new_best()`` saves the model."""
    from stable_baselines3.common.callbacks import EvalCallback

    class SuccessFirstEval(EvalCallback):
        def __init__(self) -> None:
            super().__init__(eval_env, n_eval_episodes=n_eval_episodes, eval_freq=eval_freq,
                             log_path=log_path, best_model_save_path=None, deterministic=True)
            self.best_key = (-np.inf, -np.inf)
            self.eval_s = 0.0  # wall time spent in evaluations [s]

        def _on_training_start(self) -> None:
            _calls_since_the_runs_start(self)

        def selection_keys(self) -> list[tuple[float, float]]:
            succ = self.evaluations_successes or [[0.0]] * len(self.evaluations_results)
            return [(float(np.mean(s)), float(np.mean(r)))
                    for s, r in zip(succ, self.evaluations_results, strict=True)]

        def _on_step(self) -> bool:
            due = self.eval_freq > 0 and self.n_calls % self.eval_freq == 0
            if due and self.eval_env.has_attr("rewind"):
                self.eval_env.env_method("rewind")
            n = len(self.evaluations_results)
            t0 = time.perf_counter()
            cont = super()._on_step()
            if len(self.evaluations_results) > n:
                self.eval_s += time.perf_counter() - t0
                key = self.selection_keys()[-1]
                self.logger.record("eval/selection_success", key[0])
                if key > self.best_key:
                    self.best_key = key
                    on_new_best()
            return cont

    return SuccessFirstEval()


def time_shares_callback(eval_cb):
    """Where a run's wall time goes, measured as it runs; the parts add up to the wall time:

    - ``sim_s``: the training envs' simulation, in wall time: the time inside their ``step``
      and ``reset`` (each env's ``SimClock``) summed over the envs and divided by their number
      (with ``n_envs`` > 1 they step side by side, in processes of their own); ``env_s`` is the
      sum itself, in env-seconds;
    - ``eval_s``: the evaluations (``eval_cb``), their simulation included;
    - ``update_s``: between rollouts, the learner's own work (gradient updates, logging);
    - ``glue_s``: the rest: forward passes, normalisation, buffers, callbacks, waiting for the
      slowest env, start-up.

    ``shares()`` gives them with ``learner_share``, the fraction of the wall time that is not
    the training envs' simulation (``1 - sim_s / wall_s``)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class TimeShares(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.rollout_s = self.update_s = 0.0
            self._t_start = self._t_end = self._t0 = None
            self._env_s0 = self._steps0 = None
            self._ticks0 = self.ticks = 0
            self.env_s = 0.0

        def _on_training_start(self) -> None:
            self._t0 = time.perf_counter()
            self._env_s0 = self._env_clock()
            self._ticks0 = self._env_ticks()
            self._steps0 = self.num_timesteps
            self.ticks = 0

        def _env_clock(self) -> float:
            try:
                return float(sum(self.training_env.get_attr("sim_seconds")))
            except (AttributeError, EOFError, BrokenPipeError, OSError):
                return 0.0

        def _env_ticks(self) -> int:
            try:
                return int(sum(self.training_env.get_attr("sim_ticks")))
            except (AttributeError, EOFError, BrokenPipeError, OSError):
                return 0

        def _on_rollout_start(self) -> None:
            now = time.perf_counter()
            if self._t_end is not None:
                self.update_s += now - self._t_end
            self._t_start = now

        def _on_rollout_end(self) -> None:
            self._t_end = time.perf_counter()
            self.rollout_s += self._t_end - self._t_start
            self.env_s = self._env_clock() - (self._env_s0 or 0.0)
            self.ticks = self._env_ticks() - self._ticks0

        def _on_step(self) -> bool:
            return True

        def shares(self) -> dict:
            wall = (time.perf_counter() - self._t0) if self._t0 is not None else 0.0
            n_envs = self.training_env.num_envs if self.training_env is not None else 1
            sim = self.env_s / n_envs
            return dict(wall_s=wall, sim_s=sim, env_s=self.env_s, n_envs=n_envs,
                        eval_s=eval_cb.eval_s, update_s=self.update_s,
                        glue_s=wall - sim - eval_cb.eval_s - self.update_s,
                        rollout_s=self.rollout_s,
                        decisions=self.num_timesteps - (self._steps0 or 0), ticks=self.ticks,
                        learner_share=(1.0 - sim / wall) if wall > 0 else None)

    return TimeShares()


def shares_text(sh: dict) -> str:
    """``time_shares_callback``'s shares as the end of ``train.py``'s last line (empty before
    the first rollout): seconds to one decimal and their percentages, adding up to the wall."""
    wall = sh["wall_s"]
    if sh["rollout_s"] <= 0 or not wall:
        return ""
    parts = [("simulation", sh["sim_s"]), ("evaluations", sh["eval_s"]),
             ("updates", sh["update_s"]), ("the rest", sh["glue_s"])]
    text = ", ".join(f"{name} {v:.1f} s ({100 * v / wall:.0f}%)" for name, v in parts)
    envs = sh.get("n_envs", 1)
    per_env = (f"; the simulation is {sh['env_s']:.1f} env-seconds over {envs} envs stepping "
               "side by side" if envs > 1 else "")
    return f"; of {wall:.1f} s: {text}{per_env}"


def progress_bar_callback(total: int):
    """A tqdm bar of the steps run toward ``total`` (on a terminal), closed when training ends,
    so that nothing redraws it after the run's last line."""
    from stable_baselines3.common.callbacks import BaseCallback

    class ProgressBar(BaseCallback):
        def _on_training_start(self) -> None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=self.num_timesteps, unit="steps",
                            dynamic_ncols=True)
            self._seen = self.num_timesteps

        def _on_step(self) -> bool:
            self.bar.update(self.num_timesteps - self._seen)
            self._seen = self.num_timesteps
            return True

        def _on_training_end(self) -> None:
            self.bar.close()

    return ProgressBar()


def progress_log_callback(every_s: float, eval_cb, total: int):
    """A callback that prints a progress line every ``every_s`` seconds and after each
    evaluation: steps done of ``total``, steps/s since start-up and the latest evaluation.

    For logs, CI and ``nohup``, where a progress bar is not drawn. Steps/s is measured from
    the end of the first rollout, so worker start-up and the first compilation do not count.
    """
    from stable_baselines3.common.callbacks import BaseCallback

    class ProgressLog(BaseCallback):
        def _on_training_start(self) -> None:
            self._t_start = self._t_last = time.time()
            self._warm = None  # (time, steps) at the end of the first rollout
            self._n_evals = len(eval_cb.evaluations_timesteps)

        def _on_rollout_end(self) -> None:
            if self._warm is None:
                self._warm = (time.time(), self.num_timesteps)

        def _on_step(self) -> bool:
            now = time.time()
            new_eval = len(eval_cb.evaluations_timesteps) > self._n_evals
            if new_eval or now - self._t_last >= every_s:
                self._n_evals = len(eval_cb.evaluations_timesteps)
                self._t_last = now
                print(self.line(now), flush=True)
            return True

        def line(self, now: float) -> str:
            done = self.num_timesteps
            text = f"steps {done:,}/{total:,} ({100 * done / max(total, 1):.0f}%)"
            if self._warm is not None and now > self._warm[0] and done > self._warm[1]:
                rate = (done - self._warm[1]) / (now - self._warm[0])
                text += f", {rate:.0f} steps/s, about {(total - done) / rate / 60:.0f} min left"
            else:
                text += f", starting up ({now - self._t_start:.0f} s)"
            if eval_cb.evaluations_timesteps:
                res = eval_cb.evaluations_results[-1]
                text += (f", eval at {eval_cb.evaluations_timesteps[-1]:,}: return "
                         f"{np.mean(res):.1f} +/- {np.std(res):.1f}")
            return text

    return ProgressLog()
