# The shipped recipe, stage 2: stage 1's model fine-tuned 9k decisions on courses whose ground,
# load or friction change mid-course about half the time (a friction patch 15% of the draws, a
# change course 40% of the rest; stage 1: 0% and 12.5%).
#   python train.py --config agents/configs/ppo_residual_change.yml --seed 102 --out runs/ppo
# starts from init_from below, the shipped seed's stage-1 model; from your own stage 1, add
# --init-from runs/ppo_residual/s2. The shipped policy is seed 102 from stage-1 seed 2;
# its siblings are seed 10N from stage-1 seed N.
base: ppo_residual.yml
BipedSlope-v0:
  n_timesteps: 9000
  env_wrapper:  # the draw order is patch, then change
    biped_slope_env.benchmark.suite_env.StratifiedTrainEnv: {change_fraction: 0.4, patch_fraction: 0.15}
  init_from: models/ppo_parents/s2
