# The shipped recipe, stage 1: PPO as a residual around the best constant gains, one decision
# per gait step, on the benchmark's stratified cells.
#   python train.py --config agents/configs/ppo_residual.yml --seed 2 --out runs/ppo_residual/s2
# (30k decisions, about 50 min on one core.) What it changes from ppo.yml, and why:
base: ppo.yml
BipedSlope-v0:
  n_envs: 1
  n_timesteps: !!float 3e4
  normalize: "dict(norm_obs=True, norm_reward=False)"  # success and fall terms set the scale
  n_steps: 128  # a decision is a gait step: 128 of them are about 10 courses
  batch_size: 64
  # per-step exploration: std 0.6 action units, held for a whole step (a constant 0.4-0.8
  # units away is within reach)
  policy_kwargs: "dict(log_std_init=-0.5, ortho_init=True, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  # every episode drawn as the benchmark draws its cells (never a val or heldout episode)
  env_wrapper: biped_slope_env.benchmark.suite_env.StratifiedTrainEnv
  env_kwargs:
    slope_set: null  # (null removes the base's value: the wrapper sets ground and conditions)
    step_period_s: null
    payload_kg: null
    controller_obs: true  # T and the DOB's estimates
    step_obs: true  # what the last step taught the controller
    decision: step  # the gains hold for one gait step
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
  # the residual's base: the best constant gains; each decision pays 1.0 x mean(a^2) for
  # leaving them, so the policy stays at the constant unless leaving it pays
  action_offset: models/contenders/constant_strat.json
  learning_wrapper:
    agents.training.envs.ResidualCost: {cost: 1.0}
  # model selection every 3k decisions: 43 of val's 150 episodes spread over its cells, less
  # the 22 that every evaluation of the recipe's ten recorded runs walked (they separate no
  # checkpoints: without them all ten choose the same checkpoint; agents.training.selection)
  eval_sets: [val]
  eval_episodes: 43
  eval_skip: agents/configs/val_saturated.json
  eval_freq: 3000
  checkpoint_freq: 3000
