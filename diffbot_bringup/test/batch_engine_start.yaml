# Starts of the bound-to-the-nodes test other than the paper's (batch_engine_start.test): the robot
# starts off the origin, turned, and every goal lies around it. Same layout as config/four_points.yaml.
name: batch_engine_start
start: {x: 0.05, y: -0.03, yaw: 0.7}
goals:
  - {name: ahead, x: 0.2, y: 0.1, yaw: 0.7, time_limit: 30.0}
  - {name: behind, x: -0.1, y: -0.1, yaw: -0.5, time_limit: 30.0}
  - {name: aside, x: 0.05, y: 0.12, yaw: 2.5, time_limit: 30.0}
  - {name: turned, x: 0.05, y: -0.03, yaw: -2.8, time_limit: 30.0}
