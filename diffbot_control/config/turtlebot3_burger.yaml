# ROBOTIS TurtleBot3 Burger: only what is the Burger's own, from its published specification
# (e-Manual "Specifications" and turtlebot3_bringup's burger.yaml / turtlebot3_core limits). The
# gains and tolerances come from posture_controller.yaml, which controller.launch loads first.
# Use: roslaunch diffbot_control controller.launch config:=$(rospack find diffbot_control)/config/turtlebot3_burger.yaml
wheel_radius: 0.033          # r [m] (66 mm wheel)
wheel_separation: 0.160      # L [m] (track)
max_linear_velocity: 0.22    # |v| [m/s]: the Burger's maximum translational velocity
max_angular_velocity: 2.84   # |omega| [rad/s]: the Burger's maximum rotational velocity
max_wheel_speed: 6.67        # [rad/s]: 0.22 m/s / 0.033 m, the wheel speed at the Burger's maximum velocity
# The Burger's velocity loop (Dynamixel, OpenCR profile) is slower than the simulated robot's: an
# estimate, not measured; raise it if the robot overshoots the tolerance after "reached".
stopping_time: 0.1           # [s]
