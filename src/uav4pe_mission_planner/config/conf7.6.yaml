# UAV4PE mission configuration conf7.6 (paper Table A2).
name: conf7.6
policy: pomcp
discount: 0.4
n_steps: 100
max_depth: 20
max_run_time_s: [720.0]
used_in: [simulation]
map: map-16BD
rewards:
  inspecting: 20.0
  exploring: 50.0
  landed: -10.0
  landing: -15.0
  hovering: -10.0
  illegal_move_penalty: -2.0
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
  targetFoundReward: 100
  crashReward: 0
  exitReward: -100
  toleranceIntegrity: 0.02
  toleranceConsistency: 0.02
  minIntegrityStartFly: 0.9
  minSafeIntegrity: 0.1
  minSafeConsistency: 0.1
  savePolicy: true
notes: >-
  The original file agrees with Table A2 on discount, nSteps and the six rewards.
  The original file (layout B) has no maxRunTime, maxDepthTree or solver keys: max_run_time_s, max_depth and used_in are Table A2's; solver settings are BasicPOMCP's defaults.
