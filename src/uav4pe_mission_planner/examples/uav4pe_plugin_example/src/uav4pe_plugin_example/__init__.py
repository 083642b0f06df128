"""An example UAV4PE planner plugin: the ``battery-return`` formulation and the ``explore-until-low`` policy."""
