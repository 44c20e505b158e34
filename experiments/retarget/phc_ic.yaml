# Table 2 row 2, Single PHC + IC: PHC with the interaction constraint in the keypoint fit.
extends: phc.yaml
name: retarget_phc_ic
description: Table 2 Single PHC + IC references, single-motion controller
retarget:
  method: phc_ic
