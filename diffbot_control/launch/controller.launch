<?xml version="1.0"?>
<!-- The posture controller alone, for any differential-drive base that takes geometry_msgs/Twist on
     cmd_vel and publishes nav_msgs/Odometry (a TurtleBot3, Gazebo's diff drive plugin,
     diff_drive_controller, or diffbot_sim). Goals: <ns>/goal or <ns>/move_base_simple/goal
     (geometry_msgs/PoseStamped), the go_to_pose action, or the move_base action.
     Example, a TurtleBot3 Burger:
       roslaunch diffbot_control controller.launch config:=$(rospack find diffbot_control)/config/turtlebot3_burger.yaml -->
<launch>
  <arg name="ns" default="/" doc="the robot's namespace (/: global); topics, action and parameters live inside it"/>
  <arg name="config" doc="the robot's YAML: wheel_radius, wheel_separation, max_wheel_speed, optional max_linear_velocity, max_angular_velocity (e.g. config/turtlebot3_burger.yaml)"/>
  <arg name="controller_config" default="$(find diffbot_control)/config/posture_controller.yaml" doc="gains, tolerances and timing (loaded before config, which may override them)"/>
  <arg name="output" default="cmd_vel" doc="cmd_vel (geometry_msgs/Twist) or wheel_cmd (diffbot_msgs/WheelVelocities)"/>
  <arg name="odom" default="odom" doc="the odometry topic the controller reads (relative to ns)"/>
  <arg name="cmd_vel" default="cmd_vel" doc="the topic the Twist commands go to (relative to ns)"/>
  <arg name="serve_move_base" default="true" doc="also serve the move_base action (false beside a real move_base)"/>
  <arg name="use_sim_time" default="" doc="true or false sets /use_sim_time; empty (the default) leaves it as the running system has it"/>

  <param if="$(eval use_sim_time != '')" name="/use_sim_time" value="$(arg use_sim_time)"/>

  <group ns="$(arg ns)">
    <rosparam file="$(arg controller_config)" command="load"/>
    <rosparam file="$(arg config)" command="load"/>
    <node pkg="diffbot_control" type="posture_controller_node" name="posture_controller" output="screen"
          required="true">
      <param name="output" value="$(arg output)"/>
      <param name="serve_move_base" value="$(arg serve_move_base)"/>
      <remap from="odom" to="$(arg odom)"/>
      <remap from="cmd_vel" to="$(arg cmd_vel)"/>
    </node>
  </group>
</launch>
