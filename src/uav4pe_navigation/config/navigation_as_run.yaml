# UAV4PE navigation settings that reproduce the 2022 simulation runs: the strategy as the 2022 code ran it
# (adjacent cells only, then a scan-order step), planning from the measured cell, and the never-draining battery
# of the uavasr emulator. Flight goals and dynamics keep the original's values.
strategy: as_run
pose_cell: measured
battery:
  model: constant
  constant_fraction: 0.58
target_detection: position   # position (reach the target cell) | vision (the camera sees its marker)
