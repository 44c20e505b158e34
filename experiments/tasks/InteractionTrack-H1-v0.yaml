# Benchmark task InteractionTrack-H1-v0 (frozen). Do not edit: a changed definition needs a new version
# (InteractionTrack-H1-v1). `interplay benchmark show InteractionTrack-H1-v0` prints the definition and its hash; the test
# split and the evaluation protocol are in the benchmark registry (crates/benchmark).
#
# This file is an experiment on the TRAIN split: `interplay train experiments/tasks/InteractionTrack-H1-v0.yaml`.
# The env, observations, rewards and terminations are interplay's defaults, i.e. the paper's
# Harmanoid setting (see experiments/base.yaml); retargeting is Harmanoid-Retarget.
name: InteractionTrack-H1-v0
description: "All eight built-in contact-rich categories. Train split: variants 00-04 of each category; test: 05-06."
robot:
  name: h1
data:
  source: library
  clips: [hug_00, hug_01, hug_02, hug_03, hug_04, handshake_00, handshake_01, handshake_02, handshake_03, handshake_04, high_five_00, high_five_01, high_five_02, high_five_03, high_five_04, linked_arms_00, linked_arms_01, linked_arms_02, linked_arms_03, linked_arms_04, shoulder_to_shoulder_00, shoulder_to_shoulder_01, shoulder_to_shoulder_02, shoulder_to_shoulder_03, shoulder_to_shoulder_04, dance_holding_hands_00, dance_holding_hands_01, dance_holding_hands_02, dance_holding_hands_03, dance_holding_hands_04, push_00, push_01, push_02, push_03, push_04, pat_on_back_00, pat_on_back_01, pat_on_back_02, pat_on_back_03, pat_on_back_04]
retarget:
  method: harmanoid
# Pinned when the default physics backend became `articulated`: every -v0 task was frozen on
# rapier (the definition, and so its hash, is unchanged).
env:
  sim:
    backend: rapier
