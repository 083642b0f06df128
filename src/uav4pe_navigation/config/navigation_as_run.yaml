# UAV4PE navigation settings that reproduce the 2022 simulation runs (the published behaviour is navigation.yaml).
# `experiments replay` checks them against the 2022 navigation logs; every difference from the published behaviour
# is named here with the log pattern that shows it (counts over the 1659 simulation logs).
#
# The strategy as the 2022 code ran it: adjacent cells only, then a scan-order step ("Moving to un-explored cell:
# [7, 7]" is the first move of every run that starts with Explore), planning from the measured cell.
strategy: as_run
pose_cell: measured
# The 2022 node's execution (as_run_executor.py): commands handled one after another by the subscriber thread, a
# 5 Hz timer thread exploring one move per call, one spar goal slot shared by both ("received: Inspect" followed by
# "Reached cell" 3331 times: the move cut short by Inspect counted as reached; Land, Hover and Stay on ground then
# "explore_state, Skipping command. Spar state: 4." 912, 936 and 682 times), Land to the map origin, disarm when
# the landing goal converges 0.25 m up, Stay on ground only checking the altitude when low ("Check if landed" then
# "Landed."); spar's 20 Hz timer on its own schedule against the emulator's 50 Hz, the next move leaving when spar
# reports the last one done (a cell re-commanded 8, 9 and 10 times in a row 59,888, 23,872 and 2,759 times in the
# 2022 simulation logs, 57,553, 25,226 and 3,212 in their replay).
execution: as_run
# The 2022 node's timers and spar ran on wall-clock threads (5 Hz explore timer, 20 Hz spar, 50 Hz pose): the
# as-run execution steps at the emulator's 50 Hz so that a move takes as long as it did (about 30 "Moving to"
# lines per 10 s while a cell is re-commanded).
loop_rate_hz: 50.0
# When the 2022 planner's commands came (the headless simulator; original-framework.md 1.3): its 10 s grid began
# about 20 s after the navigation started (Julia start-up; the 720 s runs have 71 commands, the last one received
# with no navigation step after it, when the emulator had already been stopped), and its first command came about
# 4.6 s late, so the second one followed after about 5.4 s (the 2022 Oct/Nov batches: take-off and one
# "Moving to un-explored cell" between the first two "received:" lines).
command_timing: {start_s: 19.5, first_delay_s: 4.6}
# The uavasr emulator's battery never drained (it reported random values between 0.40 and 0.76).
battery:
  model: constant
  constant_fraction: 0.58
target_detection: position   # position (reach the target cell) | vision (the camera sees its marker)
