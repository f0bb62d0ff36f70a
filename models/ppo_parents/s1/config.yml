args:
  out: models/ppo_parents/s1
  config: agents/configs/ppo_residual.yml
  seed: 1
  timesteps: null
  n_envs: null
  resume: false
  init_from: null
  action_offset: null
  eval_set: null
  eval_freq: null
  eval_episodes: null
  checkpoint_freq: null
  no_progress: false
  log_every_s: 60.0
  print_config: false
n_envs: 1
total_timesteps: 30000
timesteps_run_to: 30080
config_file: agents/configs/ppo_residual.yml
config_chain:
- agents/configs/ppo_residual.yml
- agents/configs/ppo.yml
config:
  n_envs: 1
  n_timesteps: 30000
  policy: MlpPolicy
  normalize: dict(norm_obs=True, norm_reward=False)
  n_steps: 128
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: dict(log_std_init=-0.5, ortho_init=True, net_arch=dict(pi=[64, 64],
    vf=[64, 64]))
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: step
    terminate_on_success: true
    course_steps: 14
    reward_weights:
      progress: 10.0
      alive: 0.0
      torso: 0.5
      cog: 0.01
      energy: 0.001
      action_rate: 0.05
      fall: 50.0
      success: 100.0
      stall: 50.0
  env_wrapper: biped_slope_env.benchmark.suite_env.StratifiedTrainEnv
  action_offset: models/contenders/constant_strat.json
  learning_wrapper:
    agents.training.envs.ResidualCost:
      cost: 1.0
  eval_sets:
  - val
  eval_episodes: 43
  eval_freq: 3000
  checkpoint_freq: 3000
  init_from: null
eval_env_kwargs:
  controller_obs: true
  step_obs: true
  decision: step
  terminate_on_success: true
  course_steps: 14
  reward_weights:
    progress: 10.0
    alive: 0.0
    torso: 0.5
    cog: 0.01
    energy: 0.001
    action_rate: 0.05
    fall: 50.0
    success: 100.0
    stall: 50.0
versions:
  python: 3.11.7
  biped-slope-env: 0.1.0
  numpy: 2.4.6
  scipy: 1.17.1
  mujoco: 4.0.1
  gymnasium: 1.4.0
  numba: 0.68.1
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
command: python train.py --config agents/configs/ppo_residual.yml --seed 1 --out models/ppo_parents/s1
provenance: trained at commit 4b72dda's predecessors (2026-12-18) by the equivalent
  command of that layout (its config.yml there has it); paths renamed to this layout
  on 2026-12-21
