# PPO for BipedSlope-v0 in rl-baselines3-zoo's format: the base every config here builds on.
# train.py reads it; so does the zoo (a file without 'base:' is plain rl-zoo YAML):
#   python -m rl_zoo3.train --algo ppo --env BipedSlope-v0 --gym-packages biped_slope_env \
#       --conf-file agents/configs/ppo.yml
BipedSlope-v0:
  n_envs: 2
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 1024
  batch_size: 128
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # start at the baseline: orthogonal init puts the action mean near zero (gain 0.01 on the
  # last layer), and a small initial std (exp(-1.6) = 0.2 in action units)
  policy_kwargs: "dict(log_std_init=-1.6, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  # the training distribution: random slopes (1-2 segments within ±15°) and conditions that
  # conflict (fast gait, payload), drawn per episode
  env_kwargs:
    slope_set: train
    step_period_s: [1.0, 3.0]
    payload_kg: [0.0, 5.0]
