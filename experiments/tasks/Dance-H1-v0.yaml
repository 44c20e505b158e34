# Benchmark task Dance-H1-v0 (frozen). Do not edit: a changed definition needs a new version
# (Dance-H1-v1). `interplay benchmark show Dance-H1-v0` prints the definition and its hash; the test
# split and the evaluation protocol are in the benchmark registry (crates/benchmark).
#
# This file is an experiment on the TRAIN split: `interplay train experiments/tasks/Dance-H1-v0.yaml`.
# The env, observations, rewards and terminations are interplay's defaults, i.e. the paper's
# Harmanoid setting (see experiments/base.yaml); retargeting is Harmanoid-Retarget.
name: Dance-H1-v0
description: "Dancing holding hands. Train split: variants 00-04 of each category; test: 05-06."
robot:
  name: h1
data:
  source: library
  clips: [dance_holding_hands_00, dance_holding_hands_01, dance_holding_hands_02, dance_holding_hands_03, dance_holding_hands_04]
retarget:
  method: harmanoid
# Pinned when the default physics backend became `articulated`: every -v0 task was frozen on
# rapier (the definition, and so its hash, is unchanged).
env:
  sim:
    backend: rapier
