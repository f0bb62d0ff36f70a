# agents/ppo_step.yml with the fast gaits drawn more often (the online-tuning study's "oversample the
# conflicts"): the static cells' gait-period band is drawn with odds 0.5 / 0.35 / 0.15 for
# T 1.0-1.6 / 1.6-2.3 / 2.3-3.0 s instead of a third each (change courses stay an eighth of
# the draws, T over 1-3 s). Why, on val (150 episodes): the five 30k ppo_step.yml seeds walk
# 30-34 of the 42 fast-gait episodes against the best constant's 31, but 34-38 of 42 at
# T 1.6-2.3 s (constant 30) and 41-42 of 42 at T 2.3-3.0 s (constant 40): the fast gaits are
# where the learners gain nothing. Everything else is ppo_step.yml's, so the two compare.
# Measured (2 seeds, 30k decisions, runs/sweep_fast): val 0.873 and 0.887 (the same seeds of
# ppo_step.yml 0.880 and 0.847), fast gaits 29/42 and 33/42: not kept (README, lever table).
#   python train.py --config agents/ppo_fast.yml --seed 0 --out runs/sweep_fast/s0
BipedSlope-v0:
  n_envs: 2
  n_timesteps: !!float 3e4
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=False)"
  n_steps: 128
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # per-step exploration: std 0.6 action units, held for a whole step (a constant 0.4-0.8
  # units away is within reach)
  policy_kwargs: "dict(log_std_init=-0.5, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  env_wrapper:  # rl-zoo's form: {class: its arguments}; bands T1.0-1.6, T1.6-2.3, T2.3-3.0
    biped_slope_env.benchmark.suite_env.StratifiedTrainEnv: {t_band_weights: [0.5, 0.35, 0.15]}
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: step
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
