# agents/ppo_step.yml with a cost on the residual (issue 15's lever "stay near the constant where
# it cannot tell better"): each decision's reward is lowered by residual_cost × mean(a²), a the
# policy's action, its residual around the offset (train.py --action-offset
# models/constant_strat.json; agents/ppo.offset_wrapper_class). Why, on val: the shipped seed's
# residuals average 0.35-0.61 action units per gain (x1.6-2.3 on the constant's gains; k5 at
# the bound in 29% of decisions, 30 val episodes), and at fast gaits on rough ground its outcomes
# flip under friction changes of a few thousandths twice as often as the constant's
# (benchmarks/outcome_sensitivity.py): large residuals the return cannot justify. At 1.0, a
# residual of 0.5 on every gain costs 0.25 a decision, 3.5 over a 14-step course, against 150
# between a completed course and a fall: it is kept wherever it buys 2-3% more success.
# Everything else is ppo_step.yml's, so the two compare.
#   python train.py --config agents/ppo_residual.yml --seed 0 --out runs/sweep_residual/s0 \
#       --action-offset models/constant_strat.json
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
  residual_cost: 1.0
