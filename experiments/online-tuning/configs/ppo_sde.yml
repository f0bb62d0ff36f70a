# agents/ppo_step.yml with generalized state-dependent exploration (gSDE, Raffin et al. 2022):
# the exploration noise is a linear function of the actor's last hidden layer whose weights are
# drawn once every 14 decisions (about one 14-step course), so an episode explores one
# consistent residual on the gains, as the constants differ from each other, rather than a
# fresh one per step. log_std -2 gives about 0.5 action units of noise with the 64 tanh units.
# Everything else is ppo_step.yml's.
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
  use_sde: true
  sde_sample_freq: 14
  policy_kwargs: "dict(log_std_init=-2.0, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  env_wrapper: biped_slope_env.benchmark.suite_env.StratifiedTrainEnv
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: step
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
