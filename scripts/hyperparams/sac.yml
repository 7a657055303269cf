# rl-zoo3 hyperparameters for the ship-landing environments (SAC), end-to-end:
#   python -m rl_zoo3.train --algo sac --env ShipLanding/Landing-v1 \
#       --gym-packages ship_landing_env -conf scripts/hyperparams/sac.yml --seed 0
# The agent's action is Landing-v1's velocity command held for 0.5 s
# (agents/features/end_to_end.py); training episodes last 40 s. A second recipe
# beside PPO (scripts/hyperparams/ppo.yml); not tuned. The measured SAC runs are
# scripts/train_agent.py --algo sac with the same wrapper, features, gamma, network
# and log_std_init (and SB3's other SAC defaults), three seeds of 100k decisions:
# 0 of 20 validation seas at every curve point (docs/rl/README.md, "SAC, from
# scratch"). No SAC entry for the Timing ids: their action (commit or hold) is
# Discrete(2), which SAC does not take.
ShipLanding/Landing-v1:
  env_wrapper:
    - agents.features.end_to_end.EndToEnd:
        decision_hz: 2.0
        features: obs_row_margins
  env_kwargs:
    episode_seconds: 40.0
  normalize: "dict(norm_obs=True, norm_reward=False)"
  n_timesteps: !!float 2e5
  policy: "MlpPolicy"
  learning_rate: !!float 3e-4
  buffer_size: 200000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: "auto"
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-1.0)"

ShipLanding/LandingIrregular-v1:
  env_wrapper:
    - agents.features.end_to_end.EndToEnd:
        decision_hz: 2.0
        features: obs_row_margins
  env_kwargs:
    episode_seconds: 40.0
  normalize: "dict(norm_obs=True, norm_reward=False)"
  n_timesteps: !!float 2e5
  policy: "MlpPolicy"
  learning_rate: !!float 3e-4
  buffer_size: 200000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: "auto"
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-1.0)"

# The v2 Landing ids, vertical only (agents/features/pilot.py, VerticalOnly; see ppo.yml).
ShipLanding/Landing-v2:
  env_wrapper:
    - agents.features.pilot.VerticalOnly:
        decision_hz: 5.0
        stack: 4
        max_sink_mps: 1.5
        time_cost: 0.05
  normalize: "dict(norm_obs=True, norm_reward=False)"
  n_timesteps: !!float 1.5e5
  policy: "MlpPolicy"
  learning_rate: !!float 3e-4
  buffer_size: 150000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.997
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: "auto"
  policy_kwargs: "dict(net_arch=[256, 256])"

ShipLanding/LandingIrregular-v2:
  env_wrapper:
    - agents.features.pilot.VerticalOnly:
        decision_hz: 5.0
        stack: 4
        max_sink_mps: 1.5
        time_cost: 0.05
  normalize: "dict(norm_obs=True, norm_reward=False)"
  n_timesteps: !!float 1.5e5
  policy: "MlpPolicy"
  learning_rate: !!float 3e-4
  buffer_size: 150000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.997
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: "auto"
  policy_kwargs: "dict(net_arch=[256, 256])"
