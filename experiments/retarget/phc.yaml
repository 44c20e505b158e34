# Table 2 row 1, Single PHC: the references of PHC retargeting each person independently,
# executed by the single-motion controller (interpretation: the HOVER-style single-robot
# tracker trained on these references, since no AMASS controller is bundled), evaluated as
# pairs, so interpenetrating references show up as collisions and falls.
extends: ../baselines/hover.yaml
name: retarget_phc
description: Table 2 Single PHC references, single-motion controller
retarget:
  method: phc
