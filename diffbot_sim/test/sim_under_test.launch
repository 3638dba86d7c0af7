<?xml version="1.0"?>
<!-- The simulator of the rostests of this package: diffbot_sim_node with the robot of
     diffbot_description (config/diffbot.yaml) in a namespace, as diffbot_bringup's sim.launch runs
     it, and optionally robot_state_publisher with the robot model (as diffbot.launch runs it). Not a
     launch entry point: those are diffbot_bringup's. -->
<launch>
  <arg name="ns" doc="robot namespace"/>
  <arg name="realtime_factor" default="5.0" doc="simulated s per wall s"/>
  <arg name="base_frame" default="base_link" doc="child frame of odom and its TF"/>
  <arg name="publish_tf" default="true" doc="broadcast odom -> base_frame"/>
  <arg name="x" default="0.0" doc="start (and reset) position x in odom [m]"/>
  <arg name="y" default="0.0" doc="start (and reset) position y in odom [m]"/>
  <arg name="yaw" default="0.0" doc="start (and reset) heading in odom [rad]"/>
  <arg name="robot_state_publisher" default="false" doc="also the robot model's TF (wheels, base_link under base_frame)"/>

  <param name="/use_sim_time" value="true"/>
  <group ns="$(arg ns)">
    <rosparam file="$(find diffbot_description)/config/diffbot.yaml" command="load"/>
    <param name="realtime_factor" value="$(arg realtime_factor)" type="double"/>
    <param name="lockstep" value="false"/>
    <remap from="/tf" to="tf"/>
    <remap from="/tf_static" to="tf_static"/>
    <node pkg="diffbot_sim" type="diffbot_sim_node" name="diffbot_sim" output="screen" required="true">
      <param name="publish_clock" value="true"/>
      <param name="base_frame" value="$(arg base_frame)"/>
      <param name="publish_tf" value="$(arg publish_tf)"/>
      <param name="initial_x" value="$(arg x)" type="double"/>
      <param name="initial_y" value="$(arg y)" type="double"/>
      <param name="initial_yaw" value="$(arg yaw)" type="double"/>
    </node>
    <group if="$(arg robot_state_publisher)">
      <param name="robot_description"
             command="$(find diffbot_description)/scripts/diffbot_description.py --base-frame $(arg base_frame)"/>
      <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
    </group>
  </group>
</launch>
