# diffbot: a ROBOTIS TurtleBot3 Burger for the simulator, so that diffbot_sim_node stands in for a
# Burger as a cmd_vel base (diffbot_control/README.md, "On a base of your own"):
#   roslaunch diffbot_bringup sim.launch config:=$(rospack find diffbot_description)/config/robots/turtlebot3_burger.yaml
# Every key of config/diffbot.yaml. The default robot is already of the Burger's size (its wheel,
# track and masses are the Burger's published ones, its inertias estimates from simple shapes, its
# wheel loop and traction estimates from its XL430 motors, each with its source below); the keys
# marked CHANGED are the Burger's own limits, the same values as the controller's
# diffbot_control/config/turtlebot3_burger.yaml (a test keeps the two equal). For your own Burger,
# fit the dynamics to a run of it: docs/IDENTIFY.md.

# ---- physical model (paper section II) ----------------------------------------------
wheel_radius: 0.033          # r [m]: TurtleBot3 Burger wheel (66 mm tyre)
wheel_separation: 0.160      # L [m]: TurtleBot3 Burger track width
chassis_mass: 0.85           # m_c [kg]: chassis, boards, battery (Burger ~1 kg total minus wheels)
wheel_mass: 0.075            # m_w [kg]: one wheel (~18 g) with its servo motor (~57 g, Dynamixel XL430)
# J_c [kg m^2]: chassis as a solid box 0.138 m x 0.178 m about its vertical axis,
#   m_c (a^2 + b^2) / 12 = 0.85 (0.138^2 + 0.178^2) / 12
chassis_inertia: 0.003593
# J_w [kg m^2]: wheel with motor about the wheel axis: tyre as a solid disc
#   (0.018 kg, r = 0.033 m: 0.5 m r^2 = 9.8e-6) plus the motor's rotor reflected
#   through its gearbox (rotor ~1e-7 kg m^2 x ratio 30^2 = 9e-5)
wheel_inertia: 1.0e-4
# J_m [kg m^2]: wheel with motor about a wheel diameter: a cylinder of m_w,
#   radius 0.02 m, length 0.05 m: m_w (r^2 / 4 + h^2 / 12) = 0.075 (1e-4 + 2.083e-4)
wheel_inertia_diameter: 2.31e-5
# d [m]: centre of mass of the chassis ahead of the wheel axle midpoint P, along +x of
#   base_link (battery over the caster, behind the axle, gives a negative value)
com_offset: -0.02
# K_in [N s/rad]: internal wheel-velocity loop gain (eq 16). With the effective mass
#   m + 2 J_w / r^2 = 1.18 kg it gives a linear time constant (m + 2J_w/r^2) r / (2 K_in)
#   of about 10 ms before saturation.
wheel_loop_gain: 2.0
# F_max [N]: traction force of one wheel at saturation. Motor continuous torque
#   ~0.05 N m at the wheel: 0.05 / 0.033 = 1.5 N (below the friction limit
#   mu m g / 3 ~ 2.6 N per wheel). Maximum acceleration 2 F_max / m = 3.0 m/s^2
#   (2 F_max / (m + 2 J_w / r^2) = 2.53 m/s^2 once the wheels' own inertia is counted).
max_traction_force: 1.5

# ---- velocity limits of this robot, for the posture controller ------------------------------
# (its gains, tolerances and timing: diffbot_control/config/posture_controller.yaml, loaded first)
max_wheel_speed: 6.67        # CHANGED: [rad/s]: 0.22 m/s / 0.033 m, the wheel speed at the Burger's maximum velocity
max_linear_velocity: 0.22    # CHANGED (new): |v| [m/s]: the Burger's maximum translational velocity (e-Manual)
max_angular_velocity: 2.84   # CHANGED (new): |omega| [rad/s]: the Burger's maximum rotational velocity (e-Manual)
stopping_time: 0.1           # CHANGED (new): [s]: its velocity loop stops slower than the default robot's

# ---- simulator ------------------------------------------------------------------------
physics_rate: 1000.0         # integration steps per simulated second (RK4) [Hz]
odom_rate: 100.0             # odom, TF, joint_states and /clock publication rate [Hz]
command_timeout: 0.5         # watchdog: references drop to zero after this [s, sim time]
realtime_factor: 1.0         # simulated s per wall s; 0 = as fast as possible
