# Reference (or measured) angular velocities of the two driving wheels.
# Positive values turn the wheel so that the robot moves forward (+x of base_link, REP 103).
# header.stamp: the time the command is valid for [sim time]
Header header
float64 right   # right wheel angular velocity omega_R [rad/s]
float64 left    # left wheel angular velocity omega_L [rad/s]
