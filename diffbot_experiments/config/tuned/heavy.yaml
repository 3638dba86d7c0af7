# tune (diffbot_experiments): posture_controller.yaml with K1, K2, K3 for heavy.yaml on default.yaml: p95 4.680 s (shipped 6.380 s, -26.6 %), 5000 of 5000 starts reached, worst path ratio 1.520 <= 1.524
# posture_controller_node: the gains, tolerances and timing of the paper's posture law (Cerkala et
# al. 2015, section III), for any robot. Loaded into the robot's namespace by
# diffbot_control/launch/controller.launch and diffbot_bringup/launch/diffbot.launch, before the
# robot's own YAML (which gives wheel_radius, wheel_separation, max_wheel_speed and optional
# max_linear_velocity / max_angular_velocity, and may override any key here). Every key the
# controller reads is set here, the optional ones to their "off" value, so that a key an earlier
# launch left in the namespace (a Burger's velocity limits) does not limit the next robot.
#
# The paper gives no gains. K1 and K2 scaled together (K3 fixed) trace the same path faster until
# the velocity limits; 2 / 6 / 2 reaches the paper's points in 3-6 s and keeps the reversing start
# for A (1 / 3 / 2 takes 6-10 s). All three must be > 0 (Lyapunov argument of Aicardi et al.).
K1: 4.77                     # gain on rho in v = K1 rho cos(alpha) [1/s]
K2: 6.55                     # gain on alpha in omega (eq 24) [1/s]
K3: 0.771                    # weight of delta in omega (eq 24) [-]
control_rate: 50.0           # controller timer [Hz]
xy_tolerance: 0.005          # goal reached when rho below this [m]
yaw_tolerance: 0.02          # ... and |goal yaw - yaw| below this [rad]
# ... and still within both after coasting on for stopping_time with the measured velocity: the time
# the robot needs to stop after a zero command [s]. 0.05 s covers a wheel loop of ~10 ms time
# constant at 2.5 m/s^2 from the final speeds of a goal (diffbot.yaml's robot); a real base with a
# slower velocity loop wants more (turtlebot3_burger.yaml).
stopping_time: 0.05
max_linear_velocity: .inf    # |v| limit [m/s]; .inf: none (a robot's YAML sets its own)
max_angular_velocity: .inf   # |omega| limit [rad/s]; .inf: none
odom_timeout: 0.5            # a goal with older odometry is aborted, the command zero [s]
# A goal whose Lyapunov function V = (rho^2 + alpha^2 + K3 delta^2) / 2 has not fallen by 1 % below
# its lowest value for this long is aborted (a blocked robot, a base that ignores its commands), as
# move_base's controller_patience [s].
patience: 5.0
# Once rho is inside half of xy_tolerance, hold the position and turn to the goal heading with
# omega = K2 (goal yaw - yaw), as DWA's latch_xy_goal_tolerance; false: the paper's law to the end
# (its four-point results). Worth it where the law turns slowly on the spot (a goal on the robot's
# own position with another heading, a centre of mass ahead of the wheels): see the README.
turn_in_place: false
