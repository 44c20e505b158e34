# Benchmark task InteractionTrack-InterX-H1-v0 (frozen). Do not edit: a changed definition
# needs a new version. It reads a user's Inter-X release (the dataset is licence-restricted:
# bring your own) and the SMPL-format body model the clips need:
#
#   interplay benchmark eval InteractionTrack-InterX-H1-v0 --policy <run> \
#     --set data.path=/data/interx/motions --set data.body=/models/smplx_neutral.npz
#
# Train and test sequences are the release's official splits (splits/train.txt and
# splits/test.txt beside or inside data.path) restricted to the categories below; the
# benchmark registry fills data.clips with those ids.
name: InteractionTrack-InterX-H1-v0
description: "Inter-X, eight contact-rich categories, official splits."
robot:
  name: h1
data:
  source: interx
  clips: [Hug, Handshake, High-five, Link arms, Shoulder to shoulder, Dance, Push, Pat on back]
retarget:
  method: harmanoid
# Pinned when the default physics backend became `articulated`: every -v0 task was frozen on
# rapier (the definition, and so its hash, is unchanged).
env:
  sim:
    backend: rapier
