<?xml version="1.0"?>
<!-- The four-point experiment of Cerkala et al. (2015), section III.A, headless: the whole robot
     (diffbot.launch) and the scenario runner, which resets the robot to the start before each goal
     A, B, C, D, drives it there through the go_to_pose action and writes into results_dir
       goal_<NAME>.csv  one row per odom message (t,x,y,phi,v,omega,wheel_ref_right,wheel_ref_left,
                        wheel_right,wheel_left,rho,alpha,delta)
       summary.csv      one row per goal (goal,goal_x,goal_y,goal_yaw,reached,time_to_reach,
                        position_error,yaw_error,path_length,min_v); written last, atomically
       diffbot.bag      with record:=true (rosbag record of diffbot.launch; results_dir must exist)
     The launch ends when the runner ends. Success: summary.csv exists and every reached is 1
     (roslaunch's exit status does not carry the runner's; rosrun's does: 0 all reached, 1 a goal
     missed, 2 setup error, 3 interrupted). -->
<launch>
  <arg name="ns" default="/" doc="robot namespace (&quot;/&quot;: global; roslaunch refuses an empty ns)"/>
  <arg name="config" default="$(find diffbot_description)/config/diffbot.yaml" doc="parameter YAML"/>
  <arg name="controller_config" default="$(find diffbot_control)/config/posture_controller.yaml" doc="the controller's gains, tolerances and timing (e.g. a tuned.yaml of rosrun diffbot_experiments tune)"/>
  <arg name="scenario" default="$(find diffbot_experiments)/config/four_points.yaml" doc="scenario YAML"/>
  <arg name="lockstep" default="true" doc="simulator waits for the controller's command at every control period: repeatable runs at any speed"/>
  <arg name="realtime_factor" default="0.0" doc="simulated s per wall s; 0 = as fast as possible (with lockstep the result does not depend on the speed)"/>
  <arg name="rviz" default="false" doc="open rviz"/>
  <arg name="record" default="false" doc="rosbag the plotted topics into results_dir/diffbot.bag"/>
  <arg name="results_dir" default="$(env PWD)/results" doc="where the CSV files (and the bag) go"/>
  <arg name="visualisation" default="$(eval arg('rviz') or arg('record'))" doc="robot_state_publisher and path_publisher, which feed rviz and the bag; by default only with rviz or record (headless they would only compete with the loop for the cores)"/>
  <arg name="required" default="true" doc="end the launch when the runner ends (rostests set false)"/>

  <include file="$(find diffbot_bringup)/launch/diffbot.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="controller_config" value="$(arg controller_config)"/>
    <arg name="realtime_factor" value="$(arg realtime_factor)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="results_dir" value="$(arg results_dir)"/>
    <arg name="visualisation" value="$(arg visualisation)"/>
  </include>

  <group ns="$(arg ns)">
    <node pkg="diffbot_experiments" type="scenario_runner" name="scenario_runner" output="screen"
          required="$(arg required)">
      <param name="scenario" value="$(arg scenario)"/>
      <param name="results_dir" value="$(arg results_dir)"/>
    </node>
  </group>
</launch>
