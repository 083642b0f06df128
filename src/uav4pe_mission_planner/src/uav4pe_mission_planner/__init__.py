"""Mission planner core: the POMDP interface and model checker, the UAV4PE formulation (states, actions,
observations, Tables 1 and 2, Algorithm 1), the configuration loader, POMCP, belief updaters and policies.
Nothing here imports rospy except the node module."""
