# The starts of the bound-to-the-nodes test (batch_engine_nodes.test): the four paper points (seed,
# III.A) and a few goals of other orientations, each run through the nodes in lockstep (the scenario
# runner) and through the batch engine. Same layout as config/four_points.yaml. G cannot be reached
# in its time limit: its rows end at its first tick + 0.5 s, in the nodes as in the engine.
name: batch_engine_points
start: {x: 0.0, y: 0.0, yaw: 0.0}
goals:
  - {name: A, x: -0.1, y:  0.1, yaw: 0.0, time_limit: 30.0}
  - {name: B, x:  0.1, y:  0.1, yaw: 0.0, time_limit: 30.0}
  - {name: C, x:  0.1, y: -0.1, yaw: 0.0, time_limit: 30.0}
  - {name: D, x: -0.1, y: -0.1, yaw: 0.0, time_limit: 30.0}
  - {name: E, x:  0.0, y:  0.15, yaw: 1.5707963267948966, time_limit: 30.0}
  - {name: F, x: -0.2, y:  0.05, yaw: 3.0, time_limit: 30.0}
  - {name: G, x:  0.3, y:  0.0, yaw: 0.0, time_limit: 0.5}
