# UAV4PE mission configuration conf0 (paper Table A1).
name: conf0
policy: always_explore
discount: 0.8
n_steps: 100
max_depth: 20
max_run_time_s: [720.0]
used_in: [simulation, emulation]
map: map-16BD
rewards:
  inspecting: 0.0
  exploring: 0.0
  landed: 0.0
  landing: 0.0
  hovering: 0.0
  illegal_move_penalty: 0.0
solver:
  tree_queries: 1000
  exploration_constant: 1.0
  max_time_s: null
  rollout_policy: random
  default_action: null
  belief: particle
  particle_count: null
# parameters of the original file that the published formulation does not use
legacy:
  targetFoundReward: 0
  crashReward: 0
  exitReward: 0
  toleranceIntegrity: 0.02
  toleranceConsistency: 0.02
  minIntegrityStartFly: 0.9
  minSafeIntegrity: 0.1
  minSafeConsistency: 0.1
  savePolicy: true
notes: >-
  conf0 is the always-Explore baseline, not a POMCP run: Table A1 gives '-' for every planner parameter. discount (0.8), n_steps (100) and the all-zero rewards are the original file's values; max_depth 20 is BasicPOMCP's default; none of them affects the baseline.
  Table A1 lists conf0 as used in simulation only; the original data also holds emulation runs of conf0 (whose stored emulation copy of the file carries conf7.2's rewards).
  The original file (layout B) has no maxRunTime, maxDepthTree or solver keys: max_run_time_s, max_depth and used_in are Table A1's; solver settings are BasicPOMCP's defaults.
