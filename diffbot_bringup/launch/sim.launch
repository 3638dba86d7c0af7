<?xml version="1.0"?>
<!-- The simulator alone: loads the robot's YAML into its namespace and runs diffbot_sim_node
     (or, with manager:=<name>, the same simulator as the nodelet diffbot_sim/SimNodelet in that
     nodelet manager), which publishes odom, TF odom->base_link, joint_states and /clock. -->
<launch>
  <arg name="ns" default="/" doc="robot namespace (/: global); topics and TF live inside it"/>
  <arg name="config" default="$(find diffbot_description)/config/diffbot.yaml" doc="parameter YAML"/>
  <arg name="lockstep" default="false" doc="simulator waits for the controller's command at every control period: repeatable runs at any speed"/>
  <arg name="realtime_factor" default="1.0" doc="simulated s per wall s; 0 = as fast as possible"/>
  <arg name="rviz" default="false" doc="open rviz (diffbot.launch draws the full scene)"/>
  <arg name="record" default="false" doc="record the plotted topics with rosbag into results_dir"/>
  <arg name="results_dir" default="$(env PWD)/results" doc="where the bag goes"/>
  <arg name="publish_clock" default="true" doc="false for every robot but one when several simulators run: they follow its /clock"/>
  <arg name="manager" default="" doc="nodelet manager (name in the robot namespace) to load the simulator into; empty: a process of its own"/>
  <arg name="base_frame" default="base_link" doc="child frame of odom and its TF (base_footprint: REP 120, as TurtleBot3 and gazebo_ros_diff_drive)"/>
  <arg name="publish_tf" default="true" doc="broadcast odom -> base_frame (false where an EKF such as robot_localization publishes it)"/>
  <arg name="x" default="0.0" doc="start (and reset) position x in odom [m]"/>
  <arg name="y" default="0.0" doc="start (and reset) position y in odom [m]"/>
  <arg name="yaw" default="0.0" doc="start (and reset) heading in odom [rad]"/>

  <param name="/use_sim_time" value="true"/>

  <group ns="$(arg ns)">
    <rosparam file="$(arg config)" command="load"/>
    <param name="realtime_factor" value="$(arg realtime_factor)" type="double"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <!-- each robot has its own TF tree: frames stay odom/base_link, topics are <ns>/tf -->
    <remap from="/tf" to="tf"/>
    <remap from="/tf_static" to="tf_static"/>

    <node if="$(eval manager == '')" pkg="diffbot_sim" type="diffbot_sim_node" name="diffbot_sim"
          output="screen" required="true">
      <param name="publish_clock" value="$(arg publish_clock)"/>
      <param name="base_frame" value="$(arg base_frame)"/>
      <param name="publish_tf" value="$(arg publish_tf)"/>
      <param name="initial_x" value="$(arg x)" type="double"/>
      <param name="initial_y" value="$(arg y)" type="double"/>
      <param name="initial_yaw" value="$(arg yaw)" type="double"/>
    </node>
    <!-- no bond: bondcpp's heartbeat timeouts run on ROS time, and at full lockstep speed its
         seconds are milliseconds of wall time, so a bond would break at random -->
    <node unless="$(eval manager == '')" pkg="nodelet" type="nodelet" name="diffbot_sim"
          args="load diffbot_sim/SimNodelet $(arg manager) --no-bond" output="screen" required="true">
      <!-- The loader only asks the manager to load the nodelet and then waits: on wall time, so it
           does not subscribe /clock (with /use_sim_time true roscpp subscribes every node to it:
           at full lockstep speed tens of thousands of messages a second that it never uses). The
           loader hands its remappings on to the nodelet, where this one names nothing it uses. -->
      <remap from="/use_sim_time" to="/diffbot_nodelet_loader_wall_time"/>
      <param name="publish_clock" value="$(arg publish_clock)"/>
      <param name="base_frame" value="$(arg base_frame)"/>
      <param name="publish_tf" value="$(arg publish_tf)"/>
      <param name="initial_x" value="$(arg x)" type="double"/>
      <param name="initial_y" value="$(arg y)" type="double"/>
      <param name="initial_yaw" value="$(arg yaw)" type="double"/>
    </node>

    <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find diffbot_description)/rviz/diffbot.rviz"/>
    <node if="$(arg record)" pkg="rosbag" type="record" name="record"
          args="-O $(arg results_dir)/diffbot.bag /clock odom joint_states wheel_cmd cmd_vel tf tf_static"/>
  </group>
</launch>
