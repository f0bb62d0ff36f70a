args:
  out: models/candidates/residual_s4
  timesteps: 30000
  n_envs: 1
  seed: 4
  config: agents/ppo_residual.yml
  resume: false
  eval_set: val
  eval_freq: 3000
  eval_episodes: 43
  checkpoint_freq: 3000
  action_offset: models/constant_strat.json
  no_progress: false
  log_every_s: 60.0
n_envs: 1
total_timesteps: 30000
timesteps_run_to: 30080
config_file: agents/ppo_residual.yml
config:
  n_envs: 2
  n_timesteps: 30000
  policy: MlpPolicy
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
  normalize:
    norm_obs: true
    norm_reward: false
    gamma: 0.99
  env_wrapper:
  - - biped_slope_env.benchmark.suite_env.StratifiedTrainEnv
    - {}
  privileged_critic: false
  residual_cost: 1.0
  hyperparams:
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
    policy_kwargs:
      log_std_init: -0.5
      ortho_init: true
      net_arch:
        pi:
        - 64
        - 64
        vf:
        - 64
        - 64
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
command: python train.py --out models/candidates/residual_s4 --seed 4 --timesteps
  30000 --config agents/ppo_residual.yml --n-envs 1 --eval-freq 3000 --eval-episodes
  43 --checkpoint-freq 3000 --action-offset models/constant_strat.json
