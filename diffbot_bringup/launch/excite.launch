<?xml version="1.0"?>
<!-- The excitation run for the identification (docs/IDENTIFY.md): excite_driver drives the robot
     through the excitation of the robot file `config` (small steps, saturating steps, turning while
     moving, both signs) and records the run into `bag` (rosbag C++ API), at the top level:
       /wheel_cmd (or /cmd_vel with output:=cmd_vel)  the wheel references the driver commands
       /joint_states                                  wheel positions, speeds and efforts
       /odom                                          pose and twist (in base_link)
     sim:=true (default): our simulator with that robot file, in lockstep at full speed; the launch
     ends when the driver is done (a required node). The driver writes <bag>.active and renames it
     to <bag> once closed: in lockstep it answers a tick only when the tick's odom and joint_states
     are in, so the bag holds every message of the run (rosbag record, a process of its own, drops
     messages when the lockstep outruns it). sim:=false: drives whatever robot runs on this master, paced on its
     clock, inside a box of half-size `box` around its start pose (required), and stops it (zero
     command) at the end, on Ctrl-C, and when odometry leaves the box or goes stale.
     Nodes start in the order written: the driver first, so that the simulator (last) waits for
     it at its first tick instead of running ahead. -->
<launch>
  <arg name="config" default="$(find diffbot_description)/config/diffbot.yaml" doc="the robot file: the simulated robot (sim) and the parameters the excitation is computed from"/>
  <arg name="bag" doc="the bag to write (a path ending in .bag; an existing file is overwritten)"/>
  <arg name="sim" default="true" doc="true: run our simulator in lockstep at full speed; false: drive the robot that is running"/>
  <arg name="output" default="wheel_cmd" doc="what the driver publishes: wheel_cmd (stamped wheel speeds) or cmd_vel (geometry_msgs/Twist; not with sim)"/>
  <arg name="box" default="0.0" doc="half-size of the square around the start pose the run stays in [m]; 0 = none (sim only)"/>
  <arg name="control_rate" default="50.0" doc="command rate [Hz] (in sim also the simulator's lockstep period)"/>
  <arg name="speed_fraction" default="0.8" doc="fraction of the robot file's max_wheel_speed the excitation uses at most"/>
  <arg name="odom_timeout" default="0.5" doc="sim:=false: stop when odometry is older than this [s]"/>

  <node pkg="diffbot_identification" type="excite_driver" name="excite_driver" output="screen" required="true">
    <param name="config" value="$(arg config)"/>
    <param name="bag" value="$(arg bag)"/>
    <!-- relative config and bag paths are the caller's folder's, not $ROS_HOME's -->
    <param name="working_directory" value="$(optenv PWD)"/>
    <param name="lockstep" value="$(arg sim)"/>
    <param name="output" value="$(arg output)"/>
    <param name="box" value="$(arg box)" type="double"/>
    <param name="control_rate" value="$(arg control_rate)" type="double"/>
    <param name="speed_fraction" value="$(arg speed_fraction)" type="double"/>
    <param name="odom_timeout" value="$(arg odom_timeout)" type="double"/>
    <!-- the simulator (or the robot's driver) takes the commands before the first one -->
    <param name="wait_for_subscribers" value="1"/>
  </node>

  <group if="$(arg sim)">
    <include file="$(find diffbot_bringup)/launch/sim.launch">
      <arg name="config" value="$(arg config)"/>
      <arg name="lockstep" value="true"/>
      <arg name="realtime_factor" value="0.0"/>
    </include>
    <!-- the simulator's lockstep period, the driver's (after the robot file: it wins) -->
    <param name="control_rate" value="$(arg control_rate)" type="double"/>
  </group>
</launch>
