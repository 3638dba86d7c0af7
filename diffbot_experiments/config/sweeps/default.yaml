# The default map (rosrun diffbot_experiments sweep --grid <this> --mark config/four_points.yaml): the
# paper's goal posture at the origin, starts 0.3 m around it on a 2.5 cm grid, 8 headings. The
# paper's four points (goals 0.1 m from both axes, seen from the goal) lie on this grid at heading 0.
# Offsets x, y from the goal [m]; headings [rad]; time_limit per run [s, sim time].
goal: {x: 0.0, y: 0.0, yaw: 0.0}
x: {min: -0.3, max: 0.3, count: 25}
y: {min: -0.3, max: 0.3, count: 25}
yaw: {count: 8}
time_limit: 30.0
