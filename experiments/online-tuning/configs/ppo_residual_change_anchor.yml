# agents/ppo_residual_change.yml (changing courses about half the draws, lr 3e-4) with a cost on
# leaving the warm start's own policy: each decision's reward is lowered by
# anchor_cost x mean((a - a_parent)^2), both as the env receives them, a_parent the --init-from
# run's deterministic action with its own frozen observation statistics (agents/anchor.py).
# Why (val, val_changing): at 3e-4 the fine-tunes gained 1-9 changing courses of 96 over their
# parents and lost up to 9 of 126 static val episodes; at 1e-4 they kept the static ones but
# gained too little. The anchor charges a departure from the parent wherever it does not pay.
# Everything else is ppo_residual_change.yml's. Screened on seeds 0-1, not kept (val 0.893, 0.853;
# val_changing 75, 74): the static loss it was for was the parents' selection on val (README).
#   python train.py --config agents/ppo_residual_change_anchor.yml --init-from models/ppo_residual_30k/s1 \
#       --seed 131 --out runs/residual_change_anchor/s1 --timesteps 9000 \
#       --action-offset models/constant_strat.json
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
  anchor_cost: 1.0
