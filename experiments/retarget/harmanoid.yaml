# Table 2 row 3, Harmanoid-Retarget: the contact-aware references, same controller.
extends: phc.yaml
name: retarget_harmanoid
description: Table 2 Harmanoid-Retarget references, single-motion controller
retarget:
  method: harmanoid
