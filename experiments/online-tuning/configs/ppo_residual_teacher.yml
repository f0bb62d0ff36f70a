# agents/ppo_residual.yml with a teacher's actor (agents/teacher.py): the actor (and the critic)
# also see the truth, agents/privileged.PRIVILEGED (the inclination under the support foot and
# 0.2 m ahead, the payload now, the friction underfoot). A diagnostic, never a contender:
# trained from scratch exactly as models/ppo_residual_30k/s0-s1 were (the same config, seeds
# and command, only the truth added), it asks whether knowing the conditions is worth anything
# a 30k-decision PPO run can learn, which bounds any observation of the load or the ground the
# robot could sense. (A 9k fine-tune with the truth, agents/ppo_residual_change_teacher.yml, did
# not learn to read it: README, "Toward goal 4".)
#   python train.py --config agents/ppo_residual_teacher.yml --seed 0 --out runs/residual_teacher/s0 \
#       --n-envs 1 --timesteps 30000 --eval-freq 3000 --eval-episodes 43 --checkpoint-freq 3000 \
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
  privileged_actor: true
