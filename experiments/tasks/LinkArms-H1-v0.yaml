# Benchmark task LinkArms-H1-v0 (frozen). Do not edit: a changed definition needs a new version
# (LinkArms-H1-v1). `interplay benchmark show LinkArms-H1-v0` prints the definition and its hash; the test
# split and the evaluation protocol are in the benchmark registry (crates/benchmark).
#
# This file is an experiment on the TRAIN split: `interplay train experiments/tasks/LinkArms-H1-v0.yaml`.
# The env, observations, rewards and terminations are interplay's defaults, i.e. the paper's
# Harmanoid setting (see experiments/base.yaml); retargeting is Harmanoid-Retarget.
name: LinkArms-H1-v0
description: "Side by side: linked arms and shoulder to shoulder. Train split: variants 00-04 of each category; test: 05-06."
robot:
  name: h1
data:
  source: library
  clips: [linked_arms_00, linked_arms_01, linked_arms_02, linked_arms_03, linked_arms_04, shoulder_to_shoulder_00, shoulder_to_shoulder_01, shoulder_to_shoulder_02, shoulder_to_shoulder_03, shoulder_to_shoulder_04]
retarget:
  method: harmanoid
# Pinned when the default physics backend became `articulated`: every -v0 task was frozen on
# rapier (the definition, and so its hash, is unchanged).
env:
  sim:
    backend: rapier
