# Table 1 row 2, HOVER: single-PHC retargeting (each person independently) and HOVER's
# teacher motion imitator (the full HOVER tracking reward table, body-position targets),
# trained single-robot and evaluated as pairs.
extends: single_robot.yaml
name: hover
description: Table 1 HOVER (single PHC retargeting, proprioception only)
retarget:
  method: phc
