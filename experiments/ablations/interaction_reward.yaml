# Table 3 row 2: vanilla + the interaction reward (no contact reward, no curriculum).
extends: ../presets/harmanoid.yaml
name: interaction_reward
description: Table 3 row 2 (+ interaction reward)
env:
  rewards:
    contact: null
    contact_penalty: null
  curriculum:
    enabled: false
