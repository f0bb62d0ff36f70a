# agents/ppo_residual_change.yml at a third of the learning rate (1e-4, not 3e-4), for
# fine-tuning ppo_residual.yml's trained seeds (train.py --init-from) with less drift from them.
# Why (val and val_changing only): fine-tuned at 3e-4, on the 49% or the 36% mixture of changing
# courses, four seeds gained 5-9 of val_changing's 96 courses over their parents, but the
# seed-1 fine-tunes lost 8-9 of val's 126 static episodes to their parent and the seed-0 ones
# -6 to +3. Everything else is ppo_residual_change.yml's.
#   python train.py --config agents/ppo_residual_change_lr.yml --init-from models/ppo_residual_30k/s1 --seed 121 \
#       --out runs/residual_change_lr/s1 --timesteps 9000 --action-offset models/constant_strat.json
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
  learning_rate: !!float 1e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # per-step exploration: std 0.6 action units, held for a whole step (a constant 0.4-0.8
  # units away is within reach)
  policy_kwargs: "dict(log_std_init=-0.5, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  env_wrapper:  # rl-zoo's form: {class: its arguments}; the draw order is patch, then change
    biped_slope_env.benchmark.suite_env.StratifiedTrainEnv: {change_fraction: 0.4, patch_fraction: 0.15}
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: step
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
  residual_cost: 1.0
