# interplay experiment: every key, with its default and meaning.
#
# Experiments compose with `extends:` (a path or a list of paths, relative to the
# file that names them). Layers merge like JSON Merge Patch (RFC 7396): maps merge
# deeply, lists and scalars replace, and `null` deletes a key. Override any key on
# the command line: `interplay config show experiments/base.yaml --set run.threads=2`.
# Unknown keys are errors that name the file, the key path and the line.

# Experiment name: runs are written to <run.output_dir>/<name>/<run-id>/.
name: base
# Free text shown in reports.
description: Defaults for every interplay experiment; presets extend this file.

robot:
  # Built-in robot model. `h1` is the Unitree H1 (19 DoF) authored in assets/robots/h1/.
  name: h1
  # Or a robot of your own: a URDF and its robot config (gains, default pose,
  # keypoints), both relative to the file that sets them. Give both or neither.
  # urdf: ../assets/robots/h1/h1.urdf
  # config: ../assets/robots/h1/h1.yaml

run:
  # One run per seed.
  seeds: [0]
  # Root of run directories.
  output_dir: runs
  # Worker threads for one run; 0 uses every core.
  threads: 0
