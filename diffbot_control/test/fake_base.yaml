# The fake base of test/controller_standalone.test: a kinematic unicycle that test_controller_standalone
# integrates from cmd_vel. Another wheel geometry than the shipped robots, and velocity limits tight
# enough that the linear and angular limits both bind on its 0.42 m goals. The test keeps its own copy
# of these values (the base's specification) and checks that this file still holds them.
wheel_radius: 0.05           # r [m]
wheel_separation: 0.30       # L [m]
max_wheel_speed: 10.0        # [rad/s]: 0.5 m/s at the rim, above what the two limits below allow
max_linear_velocity: 0.15    # |v| [m/s]
max_angular_velocity: 1.0    # |omega| [rad/s]
