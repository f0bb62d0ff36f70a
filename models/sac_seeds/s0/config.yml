args:
  out: runs/sac_context/s0
  config: agents/configs/sac_context.yml
  seed: 0
  timesteps: 30000
  n_envs: null
  resume: true
  init_from: null
  action_offset: null
  eval_set: null
  eval_freq: null
  eval_episodes: null
  checkpoint_freq: null
  no_progress: false
  log_every_s: 60.0
  torch_threads: 1
  print_config: false
n_envs: 1
total_timesteps: 30000
timesteps_run_to: 30000
config_file: agents/configs/sac_context.yml
config_chain:
- agents/configs/sac_context.yml
- agents/configs/sac_residual.yml
- agents/configs/ppo_residual.yml
- agents/configs/ppo.yml
config:
  n_envs: 1
  n_timesteps: 30000
  policy: MlpPolicy
  normalize: dict(norm_obs=True, norm_reward=False)
  batch_size: 256
  gamma: 0.99
  learning_rate: 0.0003
  ent_coef: auto
  policy_kwargs: dict(log_std_init=-0.5, net_arch=[64, 64])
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
  env_wrapper:
    biped_slope_env.benchmark.suite_env.StratifiedTrainEnv:
      change_fraction: 0.25
      patch_fraction: 0.15
      design: 2
  action_offset: models/contenders/context.json
  learning_wrapper:
    agents.training.envs.ResidualCost:
      cost: 1.0
  eval_sets:
  - val
  eval_episodes: 43
  eval_skip: agents/configs/val_saturated.json
  eval_freq: 3000
  checkpoint_freq: 3000
  algo: sac
  buffer_size: 100000
  learning_starts: 256
  train_freq: 1
  gradient_steps: 1
  tau: 0.005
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
command: python train.py --config agents/configs/sac_context.yml --seed 0 --out runs/sac_context/s0 --timesteps
  30000 --resume
earlier_commands:
- python train.py --config agents/configs/sac_context.yml --seed 0 --out runs/sac_context/s0 --timesteps
  9000
- python train.py --config agents/configs/sac_context.yml --seed 0 --out runs/sac_context/s0 --timesteps
  18000 --resume
- python train.py --config agents/configs/sac_context.yml --seed 0 --out runs/sac_context/s0 --timesteps
  30000 --resume
provenance: trained on 2026-12-21/22 at commits up to 38f5285 by the commands above (out runs/sac_context/s0);
  best model copied to models/sac_seeds/s0 on 2026-12-22
