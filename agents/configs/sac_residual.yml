# The shipped recipe's stage 1 with an off-policy learner: SAC (stable-baselines3), many
# gradient steps per decision from a replay buffer. A decision costs 50-150 ms of simulation
# and a gradient step a few ms, so learning more from each simulated step is nearly free.
#   python train.py --config agents/configs/sac_residual.yml --seed 0 --out runs/sac_residual/s0
base: ppo_residual.yml
BipedSlope-v0:
  algo: sac
  # PPO's own arguments do not apply (null removes them)
  n_steps: null
  n_epochs: null
  gae_lambda: null
  clip_range: null
  vf_coef: null
  max_grad_norm: null
  ent_coef: auto
  learning_rate: !!float 3e-4
  batch_size: 256
  buffer_size: 100000
  learning_starts: 256  # decisions of uniform random residuals before the first update
  train_freq: 1
  gradient_steps: 1  # updates per decision (one costs about 5 ms here, a decision about 70)
  tau: 0.005
  # PPO's network size; the actor starts near the constant with PPO's std
  policy_kwargs: "dict(log_std_init=-0.5, net_arch=[64, 64])"
