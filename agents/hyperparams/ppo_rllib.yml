# PPO hyperparameters for Ray RLlib (python train.py --backend rllib), keyed by env id.
# The run keys (env_kwargs, n_timesteps, num_env_runners, rollout_fragment_length,
# checkpoint_freq, fcnet_hiddens) set up the run; the others go to PPOConfig.training.
# checkpoint_freq counts training iterations (0: no checkpoints but the final one).
# Close to agents/hyperparams/ppo.yml (SB3): gamma, lambda, clip, learning rate, epochs,
# a 64-64 network.
ParachuteDescent-v0:
  env_kwargs:
    scenario: random
  n_timesteps: 500000
  num_env_runners: 2
  rollout_fragment_length: 1024
  checkpoint_freq: 10
  fcnet_hiddens: [64, 64]
  train_batch_size_per_learner: 2048
  minibatch_size: 256
  num_epochs: 10
  gamma: 0.99
  lambda_: 0.95
  lr: 0.0003
  clip_param: 0.2
  entropy_coeff: 0.0
