# The published UAV4PE formulation of conf7.1 written out as a tabular formulation (uav4pe_mission_planner.tabular):
# Tables 1 and 2 per action, as the paper prints them, and Algorithm 1's rewards per state and action with conf7.1's
# six rewards. It plans exactly as conf7.1 does (same model, same seed, same decisions); copy it to start a
# formulation of your own.
name: tabular-uav4pe
formulation:
  name: tabular
  parameters:
    states: [Landed, Hovering, Exploring, Inspecting, Landing]
    actions: [StayOnGround, Hover, Explore, Inspect, Land]
    observations: [Landed, Hovering, Exploring, Inspecting, Landing]
    # Table 2: P(next state | action), the same in every state
    T:
      StayOnGround: [0.90, 0.03, 0.01, 0.01, 0.05]
      Hover:        [0.05, 0.90, 0.01, 0.01, 0.03]
      Explore:      [0.01, 0.05, 0.90, 0.01, 0.03]
      Inspect:      [0.01, 0.05, 0.01, 0.90, 0.03]
      Land:         [0.05, 0.03, 0.01, 0.01, 0.90]
    # Table 1: P(observed state | action), the same for every next state
    Z:
      StayOnGround: [0.90, 0.03, 0.01, 0.01, 0.05]
      Hover:        [0.05, 0.90, 0.01, 0.01, 0.03]
      Explore:      [0.01, 0.05, 0.90, 0.01, 0.03]
      Inspect:      [0.01, 0.05, 0.01, 0.90, 0.03]
      Land:         [0.05, 0.03, 0.01, 0.01, 0.90]
    # Algorithm 1 with conf7.1's rewards: landed -10, landing -15, illegal move -2 (Landed with Hover, Explore,
    # Inspect), hovering -10, exploring 50, inspecting 20 (for every action in those states)
    R:
      Landed:     {StayOnGround: -10, Hover: -2, Explore: -2, Inspect: -2, Land: -15}
      Hovering:   [-10, -10, -10, -10, -10]
      Exploring:  [50, 50, 50, 50, 50]
      Inspecting: [20, 20, 20, 20, 20]
      Landing:    [-15, -15, -15, -15, -15]
    b0: Landed
    observe: flight_state
policy: pomcp
discount: 0.9
n_steps: 100
max_depth: 20
max_run_time_s: [720.0]
used_in: [simulation]
solver:
  tree_queries: 1000
  exploration_constant: 1.0
  rollout_policy: random
  belief: particle
notes: >-
  conf7.1's formulation as tables; the tests check that it builds the same arrays as the published formulation and
  flies the same mission.
