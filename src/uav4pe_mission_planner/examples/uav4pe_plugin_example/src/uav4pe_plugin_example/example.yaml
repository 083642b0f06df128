# A mission configuration that uses this package's formulation and policy (they are found through its entry
# points once the package is installed): ./uav4pe sim --conf <this file>
name: battery-return-example
formulation:
  name: battery-return
  parameters:
    battery_levels: 11
    drain_probability: 0.2
    charge_probability: 0.1
    reading_error: 0.1
policy:
  name: explore-until-low
  parameters:
    land_below_fraction: 0.3
discount: 0.95
n_steps: 100
max_depth: 20
max_run_time_s: [720.0]
solver:
  belief: particle
  particle_count: 500
