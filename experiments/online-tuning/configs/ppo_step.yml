# PPO for BipedSlope-v0 with the online-tuning study's levers: one decision per gait step (each action holds
# its gains for a whole step and sees the whole step's consequence), a reward aligned with
# success (a completed course pays 100 and is *terminated*, a fall costs 50, a stall 50; the
# shaping terms are small beside them), an observation of what the last step taught
# (step_obs), and training on the stratified distribution of the benchmark's cells
# (benchmark/suite_env.StratifiedTrainEnv), 14-step courses.
# train.py reads it; the zoo can too (env_wrapper is the zoo's key):
#   python -m rl_zoo3.train --algo ppo --env BipedSlope-v0 --gym-packages biped_slope_env \
#       --conf-file agents/ppo_step.yml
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
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: step
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
