# Table 3 row 3: vanilla + the contact reward and penalty (no interaction reward, no
# curriculum).
extends: ../presets/harmanoid.yaml
name: contact_reward
description: Table 3 row 3 (+ contact reward and penalty)
env:
  rewards:
    interaction: null
  curriculum:
    enabled: false
