# agents/ppo_step.yml with the courses where online tuning matters drawn more often (the online-tuning study's
# "oversample the conflicts"): a friction-patch course 15% of the draws instead of never, and a
# change course (ground changing four times, a payload picked up mid-course) a quarter of the
# rest (21% of all draws) instead of an eighth. On val, the five ppo_step.yml seeds walk 8-11 of
# the 12 change courses, the best constant 11: the courses that only online tuning can win are
# where the learners do worst. Everything else is ppo_step.yml's, so that the two compare.
#   python train.py --config agents/ppo_change.yml --seed 0 --out runs/change/s0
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
  env_wrapper:  # rl-zoo's form: {class: its arguments}; the draw order is patch, then change
    biped_slope_env.benchmark.suite_env.StratifiedTrainEnv: {change_fraction: 0.25, patch_fraction: 0.15}
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: step
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
