# rl-zoo3 hyperparameters for the ship-landing environments (PPO).
#   python -m rl_zoo3.train --algo ppo --env ShipLanding/Timing-v0 \
#       --gym-packages ship_landing_env -conf scripts/hyperparams/ppo.yml --seed 0
# One agent step is one decision every 0.5 s of simulated time (the forecaster's
# sample interval), observing rest features of the forecast (agents/features/decisions.py,
# the shipped policies' ``touchdown`` set). rl-zoo3
# trains plain PPO from scratch; the shipped policies were trained by
# scripts/train_agent.py with a behaviour-cloning warm start (see their JSON).
ShipLanding/Timing-v0:
  env_wrapper:
    - agents.features.decisions.TimingDecisions:
        decision_interval_s: 0.5
        features: touchdown
  normalize: "dict(norm_obs=True, norm_reward=True, gamma=0.999)"
  n_envs: 2
  n_timesteps: !!float 2e5
  policy: "MlpPolicy"
  n_steps: 256
  batch_size: 64
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.95
  ent_coef: 0.01
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64])"

ShipLanding/Landing-v0:
  env_wrapper:
    - agents.features.decisions.LandingDecisions:
        decision_interval_s: 0.5
        features: touchdown
  normalize: "dict(norm_obs=True, norm_reward=True, gamma=0.99)"
  n_envs: 2
  n_timesteps: !!float 2e5
  policy: "MlpPolicy"
  n_steps: 256
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64])"

# The v1 Timing ids (realistic sensing; TimingIrregular-v1 adds irregular seas and
# wind): the same decision recipe as Timing-v0. Checked at a tiny budget only
# (tests/scripts/test_train_agent.py); the shipped Timing agents are v0's.
ShipLanding/Timing-v1:
  env_wrapper:
    - agents.features.decisions.TimingDecisions:
        decision_interval_s: 0.5
        features: touchdown
  normalize: "dict(norm_obs=True, norm_reward=True, gamma=0.999)"
  n_envs: 2
  n_timesteps: !!float 2e5
  policy: "MlpPolicy"
  n_steps: 256
  batch_size: 64
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.95
  ent_coef: 0.01
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64])"

ShipLanding/TimingIrregular-v1:
  env_wrapper:
    - agents.features.decisions.TimingDecisions:
        decision_interval_s: 0.5
        features: touchdown
  normalize: "dict(norm_obs=True, norm_reward=True, gamma=0.999)"
  n_envs: 2
  n_timesteps: !!float 2e5
  policy: "MlpPolicy"
  n_steps: 256
  batch_size: 64
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.95
  ent_coef: 0.01
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64])"

# End-to-end (issue 15): the agent flies Landing-v1 itself, learned from scratch.
# One agent step is one velocity command held for 0.5 s (decision_hz 2: 15 control
# steps at 30 Hz); the observation is the raw one plus per-row rest margins of the
# forecast (agents/features/end_to_end.py). The curriculum recipe of the shipped
# e2e_curriculum_landing_v1 (docs/rl/README.md, run r7): episodes start centred
# 3 m above the pad on seas at 30 % of their height, and both move out to the
# env's own only while >= 75 % of an env's last 20 episodes land (hold and ramp
# are per env: train_agent's 100k and 400k over 4 envs). 120-s training episodes;
# low exploration noise; target_kl keeps PPO stable. The shipped agent is the
# 800k-decision checkpoint of `python -m scripts.train_agent` with these settings.
# e2e_scratch_landing_v1 went on from it with --init-from on the env's own task
# (300-s episodes, no curriculum, n_steps 1024 then 2048): docs/rl/README.md.
ShipLanding/Landing-v1:
  env_wrapper:
    - agents.features.end_to_end.EndToEnd:
        decision_hz: 2.0
        features: obs_row_margins
    - agents.training.curriculum.SeaCurriculum:
        start_scale: 0.3
        ramp_steps: 100000
        hold_steps: 25000
        gate: 0.75
    - agents.training.curriculum.StartCurriculum:
        start_scale: 0.0
        ramp_steps: 100000
        hold_steps: 25000
        gate: 0.75
  env_kwargs:
    episode_seconds: 120.0
  normalize: "dict(norm_obs=True, norm_reward=True, gamma=0.995)"
  n_envs: 4
  n_timesteps: !!float 1.2e6
  policy: "MlpPolicy"
  n_steps: 256
  batch_size: 128
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  ent_coef: 0.002
  target_kl: 0.02
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-2.0)"

ShipLanding/LandingIrregular-v1:
  env_wrapper:
    - agents.features.end_to_end.EndToEnd:
        decision_hz: 2.0
        features: obs_row_margins
  env_kwargs:
    episode_seconds: 40.0
  normalize: "dict(norm_obs=True, norm_reward=True, gamma=0.995)"
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: "MlpPolicy"
  n_steps: 256
  batch_size: 128
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-0.5)"

# The v2 Landing ids, vertical only (agents/features/pilot.py, VerticalOnly): the agent
# commands the descent rate relative to the pad at 5 Hz (or holds / climbs back to the
# station height); the scripted flight holds the pad laterally. Observation: the env's
# own, its rest margins and a stack of the last four decisions' states.
ShipLanding/Landing-v2:
  env_wrapper:
    - agents.features.pilot.VerticalOnly:
        decision_hz: 5.0
        stack: 4
        max_sink_mps: 1.5
        time_cost: 0.05
  normalize: "dict(norm_obs=True, norm_reward=True, gamma=0.997)"
  n_envs: 2
  n_timesteps: !!float 1.5e5
  policy: "MlpPolicy"
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.997
  gae_lambda: 0.95
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64])"

ShipLanding/LandingIrregular-v2:
  env_wrapper:
    - agents.features.pilot.VerticalOnly:
        decision_hz: 5.0
        stack: 4
        max_sink_mps: 1.5
        time_cost: 0.05
  normalize: "dict(norm_obs=True, norm_reward=True, gamma=0.997)"
  n_envs: 2
  n_timesteps: !!float 1.5e5
  policy: "MlpPolicy"
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.997
  gae_lambda: 0.95
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=[64, 64])"
