<?xml version="1.0"?>
<!-- Host B of tools/two_host_test.sh: the rest of four_points.launch (the posture controller,
     robot_state_publisher, the path publisher and the scenario runner). It loads no robot
     parameters: they come from the master on host A, loaded there by sim_host.launch, which
     must be up first. The launch ends when the runner ends; success is a summary.csv in
     results_dir with every reached = 1. -->
<launch>
  <arg name="ns" default="/" doc="robot namespace; the same on both hosts"/>
  <arg name="scenario" default="$(find diffbot_experiments)/config/four_points.yaml" doc="scenario YAML"/>
  <arg name="results_dir" doc="where the runner writes goal_*.csv and summary.csv"/>

  <group ns="$(arg ns)">
    <remap from="/tf" to="tf"/>
    <remap from="/tf_static" to="tf_static"/>

    <node pkg="diffbot_control" type="posture_controller_node" name="posture_controller" output="screen"
          respawn="true" respawn_delay="0.5">
      <remap from="/move_base_simple/goal" to="goal"/>
    </node>

    <param name="robot_description" textfile="$(find diffbot_description)/urdf/diffbot.urdf"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
    <node pkg="diffbot_bringup" type="path_publisher" name="path_publisher"/>

    <node pkg="diffbot_experiments" type="scenario_runner" name="scenario_runner" output="screen" required="true">
      <param name="scenario" value="$(arg scenario)"/>
      <param name="results_dir" value="$(arg results_dir)"/>
    </node>
  </group>
</launch>
