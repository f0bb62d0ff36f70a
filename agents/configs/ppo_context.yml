# PPO as a residual on the contextual schedule (models/contenders/context.json: the gains as a
# function of T, the load estimate and the slope estimate, searched by IPOP-CMA-ES with the
# learner's budget): the policy leaves gains chosen by context, not one constant, and falls
# back to them wherever leaving them does not pay. Its episodes are drawn as the searches draw
# theirs: a friction patch 15% of the draws, a change course a quarter of the rest, both of the
# second design (stratified.CHANGE_MIX, DESIGNS).
#   python train.py --config agents/configs/ppo_context.yml --seed 0 --out runs/ppo_context/s0
base: ppo_residual.yml
BipedSlope-v0:
  env_wrapper:
    biped_slope_env.benchmark.suite_env.StratifiedTrainEnv: {change_fraction: 0.25, patch_fraction: 0.15, design: 2}
  action_offset: models/contenders/context.json
