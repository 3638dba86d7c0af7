<?xml version="1.0"?>
<!-- A fleet of `robots` diffbots in one simulator, driven by one controller process (or, with
     nodelet:=true, both in one nodelet manager). Robot i lives in the namespace <ns>/robot_<i> with
     the topics and services of one robot (wheel_cmd, cmd_vel, odom, joint_states, goal, go_to_pose,
     controller_state; reset, set_pose); its TF frames are robot_<i>/odom and robot_<i>/base_link on
     /tf, and it starts at the origin of its own odom frame. All robots share diffbot.yaml and one
     simulated clock. With goals:=true, fleet_goals sends robot i the goal i mod 4 of four_points.yaml
     (A, B, C, D) and the launch ends when every robot has answered (see fleet_goals.py for its
     exit code and results_file). -->
<launch>
  <arg name="robots" default="10" doc="number of robots (>= 1)"/>
  <arg name="ns" default="/" doc="namespace of the fleet; robot i is ns/robot_i"/>
  <arg name="config" default="$(find diffbot_description)/config/diffbot.yaml" doc="parameter YAML shared by every robot"/>
  <arg name="lockstep" default="false" doc="simulator waits for every robot's command at every control period"/>
  <arg name="realtime_factor" default="1.0" doc="simulated s per wall s; 0 = as fast as possible"/>
  <arg name="nodelet" default="true" doc="simulator and controllers as nodelets in one manager (fleet_manager); false: two processes"/>
  <arg name="goals" default="true" doc="send each robot a goal and end the launch when all have answered"/>
  <arg name="scenario" default="$(find diffbot_experiments)/config/four_points.yaml" doc="goals of fleet_goals"/>
  <arg name="results_file" default="" doc="fleet_goals writes one CSV row per robot here (empty: none)"/>
  <arg name="timeout" default="120.0" doc="wall-clock limit of fleet_goals [s]"/>
  <arg name="required" default="true" doc="end the launch when fleet_goals ends (rostests set false)"/>

  <param name="/use_sim_time" value="true"/>

  <group ns="$(arg ns)">
    <rosparam file="$(find diffbot_control)/config/posture_controller.yaml" command="load"/>
    <rosparam file="$(arg config)" command="load"/>
    <param name="realtime_factor" value="$(arg realtime_factor)" type="double"/>
    <param name="lockstep" value="$(arg lockstep)"/>

    <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="fleet_manager" args="manager"
          output="screen" required="true"/>
    <!-- no bond: bondcpp's heartbeat timeouts run on ROS time (see sim.launch) -->
    <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="diffbot_sim"
          args="load diffbot_sim/SimNodelet fleet_manager --no-bond" output="screen" required="true">
      <!-- The loader only asks the manager to load the nodelet and then waits: on wall time, so it
           does not subscribe /clock (with /use_sim_time true roscpp subscribes every node to it:
           at full lockstep speed tens of thousands of messages a second that it never uses). The
           loader hands its remappings on to the nodelet, where this one names nothing it uses. -->
      <remap from="/use_sim_time" to="/diffbot_nodelet_loader_wall_time"/>
      <param name="robots" value="$(arg robots)"/>
    </node>
    <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="posture_controller"
          args="load diffbot_control/PostureControllerNodelet fleet_manager --no-bond" output="screen" required="true">
      <!-- The loader only asks the manager to load the nodelet and then waits: on wall time, so it
           does not subscribe /clock (with /use_sim_time true roscpp subscribes every node to it:
           at full lockstep speed tens of thousands of messages a second that it never uses). The
           loader hands its remappings on to the nodelet, where this one names nothing it uses. -->
      <remap from="/use_sim_time" to="/diffbot_nodelet_loader_wall_time"/>
      <param name="robots" value="$(arg robots)"/>
    </node>

    <node unless="$(arg nodelet)" pkg="diffbot_sim" type="diffbot_sim_node" name="diffbot_sim"
          output="screen" required="true">
      <param name="robots" value="$(arg robots)"/>
    </node>
    <node unless="$(arg nodelet)" pkg="diffbot_control" type="posture_controller_node" name="posture_controller"
          output="screen" required="true">
      <param name="robots" value="$(arg robots)"/>
      <!-- in lockstep its ROS time from robot_0's odometry (diffbot_control/README.md) -->
      <param name="clock_from_odom" value="$(arg lockstep)"/>
    </node>

    <node if="$(arg goals)" pkg="diffbot_bringup" type="fleet_goals.py" name="fleet_goals" output="screen"
          required="$(arg required)">
      <param name="robots" value="$(arg robots)"/>
      <param name="scenario" value="$(arg scenario)"/>
      <param name="results_file" value="$(arg results_file)"/>
      <param name="timeout" value="$(arg timeout)"/>
    </node>
  </group>
</launch>
