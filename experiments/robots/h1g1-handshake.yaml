# The README's main job on a mixed pair: the built-in handshake_00 (its first 4 s) retargeted
# with Harmanoid so that person 0 becomes a Unitree H1 (19 DoF) and person 1 a Unitree G1
# (29 DoF), then PPO with one actor per robot (their action spaces differ).
# interplay train experiments/robots/h1g1-handshake.yaml
#
# Each person is shaped and fitted as its own robot, and the contact-aware steps work across
# the two bodies. The H1 keeps the recipe's ankle gains; the G1 has its own files' gains.
extends: ../quickstart.yaml
name: h1g1-handshake
description: PPO with one actor per robot on handshake_00 retargeted onto an H1 and a G1.
robot:
  # null deletes the recipe's H1 ankle gains here: with `robots`, they go into the H1's entry.
  joints: null
robots:
  - name: h1
    joints:
      left_ankle_joint: {kp: 80.0, kd: 4.0}
      right_ankle_joint: {kp: 80.0, kd: 4.0}
  - g1
