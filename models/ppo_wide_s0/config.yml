args:
  out: runs/ppo_wide_s0
  timesteps: 60000
  n_envs: 2
  seed: 0
  config: agents/ppo_wide.yml
  resume: false
  eval_set: val
  eval_freq: 5000
  eval_episodes: 8
  checkpoint_freq: 10000
  action_offset: null
  no_progress: true
n_envs: 2
total_timesteps: 60000
config_file: agents/ppo_wide.yml
config:
  n_envs: 2
  n_timesteps: 200000
  policy: MlpPolicy
  env_kwargs:
    controller_obs: true
    decision_period_s: 0.5
    reward_weights:
      fall: 100.0
    slope_set: train
    train_angle_deg:
    - -20.0
    - 30.0
    friction:
    - 0.8
    - 1.2
    step_period_s:
    - 1.0
    - 3.0
    payload_kg:
    - 0.0
    - 5.0
  normalize:
    norm_obs: true
    norm_reward: true
    gamma: 0.95
  hyperparams:
    n_steps: 256
    batch_size: 64
    n_epochs: 10
    gamma: 0.95
    gae_lambda: 0.95
    learning_rate: 0.0003
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    policy_kwargs:
      log_std_init: -1.0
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
  decision_period_s: 0.5
  reward_weights:
    fall: 100.0
  slope_set: val
  train_angle_deg:
  - -20.0
  - 30.0
  friction:
  - 0.8
  - 1.2
  step_period_s:
  - 1.0
  - 3.0
  payload_kg:
  - 0.0
  - 5.0
versions:
  python: 3.11.7
  biped_slope_env: 0.1.0
  mujoco: 4.0.1
  gymnasium: 1.4.0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
command: python train.py --timesteps 60000 --n-envs 2 --seed 0 --out runs/ppo_wide_s0
  --config agents/ppo_wide.yml --eval-freq 5000 --checkpoint-freq 10000 --no-progress
