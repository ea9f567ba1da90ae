# PPO hyperparameters, RL Zoo style: keyed by env id. Run keys beside PPO's arguments:
# env_kwargs, normalize, n_envs, n_timesteps, policy and the optional eval_freq and
# checkpoint_freq (in environment steps; defaults 20000 and 100000).
ParachuteDescent-v0:
  env_kwargs:
    scenario: random
  normalize: true
  n_envs: 2
  n_timesteps: 500000
  policy: MlpPolicy
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64, 64]
