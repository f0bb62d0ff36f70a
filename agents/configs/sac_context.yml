# ppo_context.yml's task with SAC (sac_residual.yml's learner): the same draws, base and
# selection, for comparing what each learner gets from a simulated decision.
#   python train.py --config agents/configs/sac_context.yml --seed 0 --out runs/sac_context/s0
base: sac_residual.yml
BipedSlope-v0:
  env_wrapper:
    biped_slope_env.benchmark.suite_env.StratifiedTrainEnv: {change_fraction: 0.25, patch_fraction: 0.15, design: 2}
  action_offset: models/contenders/context.json
