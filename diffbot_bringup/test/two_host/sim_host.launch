<?xml version="1.0"?>
<!-- Host A of tools/two_host_test.sh: the simulator half of four_points.launch (what sim.launch
     starts). The master runs beside it on the same host (roscore), the controller and the
     scenario runner on host B (controller_host.launch). -->
<launch>
  <arg name="ns" default="/" doc="robot namespace; the same on both hosts"/>
  <arg name="config" default="$(find diffbot_description)/config/diffbot.yaml" doc="parameter YAML"/>
  <arg name="lockstep" default="true" doc="simulator waits for the controller's command at every control period"/>
  <arg name="realtime_factor" default="0.0" doc="simulated s per wall s; 0 = as fast as possible"/>

  <param name="/use_sim_time" value="true"/>

  <group ns="$(arg ns)">
    <!-- the master keeps the parameters: the nodes of host B read them from there -->
    <rosparam file="$(find diffbot_control)/config/posture_controller.yaml" command="load"/>
    <rosparam file="$(arg config)" command="load"/>
    <param name="realtime_factor" value="$(arg realtime_factor)" type="double"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <remap from="/tf" to="tf"/>
    <remap from="/tf_static" to="tf_static"/>

    <node pkg="diffbot_sim" type="diffbot_sim_node" name="diffbot_sim" output="screen" required="true">
      <param name="publish_clock" value="true"/>
    </node>
  </group>
</launch>
