# agents/ppo_residual_change.yml with a second decision in a step: at the start of the arc, when
# an early toe or heel contact starts the arched reference (Eq. 13-18; BipedSlope-v0
# decision="arc"), the online-tuning study's "optionally also at the start of the arc". Why: on fresh train-role
# draws with the best constant, 71% of the change courses' steps and 68% of the patch courses'
# have an arc, whose decision would hold for a median 0.29 s (10% of the step; 63% of them
# longer than 0.2 s), the step's end, where the landing is decided
# (benchmarks/arc_decisions.py). Everything else is ppo_residual_change.yml's, for fine-tuning
# the same parents (train.py --init-from models/ppo_residual_30k/sN), so the two compare.
# Outcome (four seeds, runs/residual_change_arc/s0-s3, 2026-12-19): on 96 fresh changing
# courses (benchmarks/changing_screen.py --generation 916) +0.003 [-0.039, +0.044] over the
# one-decision siblings, pooled; not taken further (README "Toward goal 4").
#   python train.py --config agents/ppo_residual_change_arc.yml --init-from models/ppo_residual_30k/s0 \
#       --seed 150 --out runs/residual_change_arc/s0 --n-envs 1 --timesteps 9000 --eval-freq 3000 \
#       --eval-episodes 43 --checkpoint-freq 3000 --action-offset models/constant_strat.json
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
  env_wrapper:  # rl-zoo's form: {class: its arguments}; the draw order is patch, then change
    biped_slope_env.benchmark.suite_env.StratifiedTrainEnv: {change_fraction: 0.4, patch_fraction: 0.15}
  env_kwargs:
    controller_obs: true
    step_obs: true
    decision: arc  # also at the arc's start (ppo_residual_change.yml: step)
    terminate_on_success: true
    course_steps: 14
    reward_weights: {progress: 10.0, alive: 0.0, torso: 0.5, cog: 0.01, energy: 0.001,
                     action_rate: 0.05, fall: 50.0, success: 100.0, stall: 50.0}
  residual_cost: 1.0
