# Tiny retargeting for tests: 12-frame clips, few optimiser iterations.
data:
  max_frames: 12
retarget:
  cache_dir: null
  params:
    shape_fit: {iterations: 60}
    motion_fit: {iterations: 20}
    harmanoid:
      shape_fit: {iterations: 60}
      root_offset: {iterations: 20}
      refine: {iterations: 10}
