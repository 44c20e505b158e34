# Quickstart: two H1 robots learn the scripted reach-to-handshake pair on 2 cores.
# interplay train experiments/quickstart.yaml
extends: base.yaml
name: quickstart
description: PPO with a shared actor on the scripted handshake-reach pair; a small budget.
data:
  source: scripted
env:
  clips: {clip: reach_hands}
  episode_s: 4.0
run:
  iterations: 40
  n_envs: 8
  eval_episodes: 4
