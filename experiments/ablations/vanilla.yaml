# Table 3 row 1, "vanilla single-policy training": Harmanoid-Retarget references and the
# interactive observations (the paper does not say; we keep them so the rows differ only in
# the rewards and the curriculum), tracking rewards only, no curriculum.
extends: ../presets/harmanoid.yaml
name: vanilla
description: Table 3 row 1 (no interaction reward, no contact reward, no curriculum)
env:
  rewards:
    interaction: null
    contact: null
    contact_penalty: null
  curriculum:
    enabled: false
