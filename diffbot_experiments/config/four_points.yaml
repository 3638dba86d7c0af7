# The four-point experiment of Cerkala, Jadlovska, Klein (2015), section III.A: every run starts at
# the origin with phi = 0; the goals lie 0.1 m from both axes, final orientation 0.
# Read by the scenario runner (~scenario); poses in the odom frame [m, m, rad], time_limit [s, sim time]
# from sending the goal to its result.
name: four_points
start: {x: 0.0, y: 0.0, yaw: 0.0}
goals:
  - {name: A, x: -0.1, y:  0.1, yaw: 0.0, time_limit: 30.0}
  - {name: B, x:  0.1, y:  0.1, yaw: 0.0, time_limit: 30.0}
  - {name: C, x:  0.1, y: -0.1, yaw: 0.0, time_limit: 30.0}
  - {name: D, x: -0.1, y: -0.1, yaw: 0.0, time_limit: 30.0}
