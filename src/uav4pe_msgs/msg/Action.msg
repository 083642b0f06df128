# One planner decision, published by the mission planner node every planning period (10 s of ROS time by default).

# Actions (the original's command ids on uav4pe_mission_planner/command)
uint8 STAY_ON_GROUND=0  # land if airborne, then stay on the ground (charging, processing, idle)
uint8 HOVER=1           # take off if landed, otherwise hold the position
uint8 EXPLORE=2         # take off if landed, then move cell by cell along the exploration strategy
uint8 INSPECT=3         # take off if landed, then descend to the inspecting altitude over the current cell
uint8 LAND=4            # fly to the closest reachable safe cell, descend and land

std_msgs/Header header       # stamp: ROS time of the decision
uint8 action                 # one of the action constants above
uint32 decision_number       # 1 for the first decision of the mission, then counting up
# Planner information
uint32 tree_queries          # POMCP tree queries (simulations) run for this decision; 0 for a fixed policy
float64 planning_time_s      # wall-clock seconds spent planning this decision
float64[5] root_values       # estimated value of each root action, indexed by action id; NaN if never tried
uint32[5] root_visits        # visit count of each root action, indexed by action id
float64[5] belief            # belief over the five flight states before the decision, indexed by state; sums to 1
