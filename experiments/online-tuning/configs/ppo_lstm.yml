# agents/ppo_step.yml with memory (the online-tuning study's last lever): sb3-contrib's RecurrentPPO, an LSTM of
# 64 units before the actor's and the critic's layers, so a decision can draw on every step of
# the course so far, not only on the last step's summary (step_obs): what a change course asks
# of online tuning. Everything else is ppo_step.yml's. rl-zoo trains it as --algo ppo_lstm.
BipedSlope-v0:
  n_envs: 2
  n_timesteps: !!float 3e4
  policy: 'MlpLstmPolicy'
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
  policy_kwargs: "dict(log_std_init=-0.5, ortho_init=True, lstm_hidden_size=64, n_lstm_layers=1,
    shared_lstm=False, enable_critic_lstm=True, net_arch=dict(pi=[64], vf=[64]))"
  env_wrapper: biped_slope_env.benchmark.suite_env.StratifiedTrainEnv
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: step
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
