# The README's main job on a Unitree G1 pair: the built-in handshake_00 (its first 4 s)
# retargeted with Harmanoid onto two G1s (assets/robots/g1), then PPO with a shared actor.
# interplay train experiments/robots/g1-handshake.yaml
#
# Everything robot-specific comes from the G1's files: gains and per-joint action scales
# (BeyondMimic's armature-derived G1 values), the SMPL correspondence, the link of each SMPL
# body part for the contact masks and the env's keypoint sets. The recipe is the quickstart's,
# less its H1 ankle gains (the G1's are BeyondMimic's as authored).
extends: ../quickstart.yaml
name: g1-handshake
description: PPO with a shared actor on handshake_00 retargeted onto two Unitree G1s.
robot:
  name: g1
  # null deletes the quickstart's H1 ankle gains (the G1's joints have other names).
  joints: null
