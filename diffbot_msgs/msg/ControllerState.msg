# State of the posture controller, published at control_rate.
uint8 IDLE=0          # no goal: commanding zero
uint8 ACTIVE=1        # driving towards the goal
uint8 REACHED=2       # goal reached within tolerance: holding, commanding zero
uint8 ODOM_TIMEOUT=3  # odometry stale: commanding zero until it returns

Header header
uint8 status
string message                    # human-readable reason for the status
geometry_msgs/PoseStamped goal    # active goal, in the odom frame (zero when IDLE)
float64 rho           # distance to the goal position (eq 17) [m]
float64 alpha         # orientation error (eq 22), wrapped to (-pi, pi] [rad]
float64 delta         # heading angle error in the goal frame (eq 18-21 by atan2) [rad]
float64 v             # commanded linear velocity (eq 23, after wheel-speed scaling) [m/s]
float64 omega         # commanded angular velocity (eq 24, after wheel-speed scaling) [rad/s]
float64 wheel_right   # commanded right wheel angular velocity [rad/s]
float64 wheel_left    # commanded left wheel angular velocity [rad/s]
float64 yaw_error     # goal yaw minus robot yaw, wrapped to (-pi, pi] [rad]
