# agents/ppo_step.yml with an asymmetric actor-critic (the online-tuning study's lever, agents/privileged.py):
# the critic also sees the true inclination under the support foot and ahead of the hip, the
# payload and the friction under the support foot; the actor sees exactly what ppo_step's sees.
# Everything else is ppo_step.yml's, so that the two compare.
# train.py and sweep.py read it (privileged_critic is this project's key, not the zoo's):
#   python train.py --config agents/ppo_critic.yml --seed 0 --out runs/critic/s0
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
  env_wrapper: biped_slope_env.benchmark.suite_env.StratifiedTrainEnv
  privileged_critic: true
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: step
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
