# Harmanoid (paper Table 1 row 3, Table 3 row 4): Harmanoid-Retarget references, the
# interactive observations, the interaction reward, the contact reward and penalty and the
# curriculum, one shared PPO policy for both robots. These are base.yaml's defaults; this
# file names them so ablations and grids can point at the method.
extends: [../base.yaml, ../layers/recipe.yaml]
name: harmanoid
description: Harmanoid-Retarget + interactive observations + interaction and contact rewards + curriculum
retarget:
  method: harmanoid
env:
  curriculum:
    enabled: true
run:
  iterations: 2000
  n_envs: 64
