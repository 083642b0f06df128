# The energy- and target-aware formulation (uav4pe_mission_planner.energy): battery level and target hidden,
# observed through a noisy battery reading and the camera's detection. Every number below says where it comes from.
name: uav4pe-energy
formulation:
  name: uav4pe-energy
  parameters:
    # the headless simulator's and the planner node's decision period (planning_period_s)
    decision_period_s: 10.0
    # battery levels from empty to full: 61 levels of 1/60, so that a decision period of flight (10 s of the 600 s
    # endurance) drains exactly one level, as deterministic as the simulator's linear drain (coarser levels would
    # need random level drops, whose spread over a 20-step horizon is several levels); 10 % and 30 % are levels
    battery_levels: 61
    # uav4pe_navigation config/navigation.yaml, battery: a linear drain from full to empty in 600 s of flight,
    # a linear charge from empty to full in 1200 s on the ground, disarmed (uav4pe_environments.battery)
    flight_endurance_s: 600.0
    charge_time_s: 1200.0
    # navigation.yaml battery_safety: an emergency landing at or below 10 %, take-off refused until above 30 %
    critical_fraction: 0.10
    resume_fraction: 0.30
    # navigation.yaml battery.initial_fraction
    initial_battery_fraction: 1.0
    # assumed sensor model: the battery reading is one level (1.7 %) low with this probability, one level high
    # with the same, exact otherwise (a state-of-charge estimate good to about 2 %)
    battery_reading_error: 0.1
    # the unexplored share of the map in 10 % levels (level 0: the map is fully explored)
    explored_levels: 11
    # measured by the headless simulator: seconds of Explore flight per 10 % level of the map, from the first level
    # to the last, mean of the four maps (always-Explore, conf0, from the end of the take-off; the two map pairs
    # differ by under 4 s per level except the last, 160 s on map-16A/B and 127 s on map-16AD/BD, where the
    # strategy flies to the scattered cells left): ./uav4pe sim --conf conf0 --map MAP, events cell_reached
    level_exploration_time_s: [30.2, 26.5, 24.6, 29.8, 24.5, 29.9, 27.8, 25.6, 28.7, 143.8]
    # uav4pe_navigation executor: take-off delay 3 s, then a 1.2 m climb at 1 m/s and the convergence (flight_goals)
    takeoff_time_s: 5.0
    # measured: of the Land and Stay on ground commands given in the air, 58 % (94 of 163) had touched down at the
    # next decision (the conf7.1 sim-vision campaign of the planner README, 48 runs on the four maps)
    landing_probability: 0.58
    # uav4pe_vision (python -m uav4pe_vision.bench --rates): the marker fully in view is detected in 98 to 100 %
    # of the views (the lowest, 0.98, with 1.5 px blur); a marker cut by the image edge is never detected
    detection_probability: 0.98
    # uav4pe_vision: no wrong fix in any scenario
    false_detection_probability: 0.0
    # assumed: the reported flight state differs from the model's prediction in 5 % of the periods (a landing or a
    # take-off that takes longer than one period); it keeps the belief filter alive when that happens
    flight_state_error: 0.05
    # rewards: a cost per period until the mission ends (explored and landed), progress, the two goals, and the
    # two failures the campaign counts (an emergency landing; a battery run empty in the air, an unsafe landing)
    reward_step: -1.0
    reward_explored_level: 10.0
    reward_full_exploration: 100.0
    reward_target_found: 100.0
    penalty_emergency_landing: -200.0
    penalty_unsafe_landing: -1000.0
    # POMCP's rollouts (solver.rollout_policy: formulation) explore while the battery is above this, then land:
    # the navigation's emergency landing starts at 10 %, and a landing takes up to two periods (3 %)
    rollout_land_below_fraction: 0.15
policy: pomcp
# 0.9: a horizon of about ten periods (100 s) is enough to see an emergency landing coming, and a shorter horizon
# keeps the returns' spread small (at 0.95 it is twice as large, for the same gap between the actions)
discount: 0.9
n_steps: 100
max_depth: 20
max_run_time_s: [720.0]
used_in: [simulation]
solver:
  tree_queries: 1000
  # of the order of the returns' spread (5 to 25): 1.0 would make UCB greedy on the first lucky rollouts
  exploration_constant: 10.0
  max_time_s: null
  # the formulation's rollout policy (explore, land when the battery is low): random rollouts also fly Hover and
  # Inspect at random and make every action look about as good as another
  rollout_policy: formulation
  default_action: null
  belief: particle
  particle_count: null
notes: >-
  The energy- and target-aware formulation named in the paper's section 7 (future work: energy storage dynamics,
  environment-aware observations). See the planner README for the campaign against conf7.1.
