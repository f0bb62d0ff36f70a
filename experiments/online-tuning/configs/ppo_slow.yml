# PPO for BipedSlope-v0: agents/ppo_observe.yml with a five times longer decision period (0.5 s:
# a gain change then acts over a sixth of a 3 s swing, and an episode is ~60 decisions instead of
# ~300), shorter rollouts so that as many updates fit, and gamma for the same ~10 s horizon.
# train.py reads it; the zoo can too:
#   python -m rl_zoo3.train --algo ppo --env BipedSlope-v0 --gym-packages biped_slope_env \
#       --conf-file agents/ppo_slow.yml
BipedSlope-v0:
  n_envs: 2
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 256
  batch_size: 64
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # start at the baseline: orthogonal init puts the action mean near zero (gain 0.01 on the
  # last layer)
  policy_kwargs: "dict(log_std_init=-1.0, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  # the training distribution: random slopes (1-2 segments within ±15°) and conditions that
  # conflict (fast gait, payload), drawn per episode
  env_kwargs:
    controller_obs: true
    decision_period_s: 0.5
    reward_weights: {fall: 100.0}
    slope_set: train
    step_period_s: [1.0, 3.0]
    payload_kg: [0.0, 5.0]
