<?xml version="1.0"?>
<!-- The whole robot: simulator, posture controller, robot_state_publisher (wheel TF from
     joint_states), the travelled path, and optionally rviz and a rosbag of the plotted topics.
     Send a goal: rostopic pub <ns>/goal geometry_msgs/PoseStamped ..., the go_to_pose or move_base
     action, or rviz's 2D Nav Goal (move_base_simple/goal). -->
<launch>
  <arg name="ns" default="/" doc="robot namespace (/: global); topics and TF live inside it"/>
  <arg name="config" default="$(find diffbot_description)/config/diffbot.yaml" doc="the robot's parameter YAML (loaded after controller_config: it may override its keys)"/>
  <arg name="controller_config" default="$(find diffbot_control)/config/posture_controller.yaml" doc="the controller's gains, tolerances and timing"/>
  <arg name="output" default="wheel_cmd" doc="what the controller publishes: wheel_cmd (stamped wheel speeds) or cmd_vel (geometry_msgs/Twist, as for any diff-drive base; not with lockstep)"/>
  <arg name="serve_move_base" default="true" doc="the controller also serves the move_base action (false beside a real move_base)"/>
  <arg name="lockstep" default="false" doc="simulator waits for the controller's command at every control period: repeatable runs at any speed"/>
  <arg name="realtime_factor" default="1.0" doc="simulated s per wall s; 0 = as fast as possible"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/diffbot.rviz"/>
  <arg name="record" default="false" doc="record the plotted topics with rosbag into results_dir"/>
  <arg name="results_dir" default="$(env PWD)/results" doc="where the bag goes"/>
  <arg name="publish_clock" default="true" doc="false for every robot but one when several simulators run: they follow its /clock"/>
  <arg name="visualisation" default="true" doc="robot_state_publisher and path_publisher (what rviz draws); false for the leanest loop"/>
  <arg name="respawn_controller" default="true" doc="restart the controller if it dies"/>
  <arg name="nodelet" default="false" doc="simulator and controller as nodelets in one manager (diffbot_manager): messages pass without serialisation"/>
  <arg name="base_frame" default="base_link" doc="child frame of odom; the robot model's root link follows it (base_footprint: REP 120)"/>
  <arg name="publish_tf" default="true" doc="broadcast odom -> base_frame (false where an EKF publishes it)"/>
  <arg name="x" default="0.0" doc="start (and reset) position x in odom [m]"/>
  <arg name="y" default="0.0" doc="start (and reset) position y in odom [m]"/>
  <arg name="yaw" default="0.0" doc="start (and reset) heading in odom [rad]"/>
  <arg if="$(arg nodelet)" name="manager" value="diffbot_manager"/>
  <arg unless="$(arg nodelet)" name="manager" value=""/>

  <rosparam file="$(arg controller_config)" command="load" ns="$(arg ns)"/>
  <include file="$(find diffbot_bringup)/launch/sim.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="realtime_factor" value="$(arg realtime_factor)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="record" value="false"/>
    <arg name="publish_clock" value="$(arg publish_clock)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="publish_tf" value="$(arg publish_tf)"/>
    <arg name="x" value="$(arg x)"/>
    <arg name="y" value="$(arg y)"/>
    <arg name="yaw" value="$(arg yaw)"/>
  </include>

  <group ns="$(arg ns)">
    <remap from="/tf" to="tf"/>
    <remap from="/tf_static" to="tf_static"/>

    <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
          output="screen" required="true"/>
    <node unless="$(arg nodelet)" pkg="diffbot_control" type="posture_controller_node" name="posture_controller"
          output="screen" respawn="$(arg respawn_controller)" respawn_delay="0.5">
      <param name="output" value="$(arg output)"/>
      <param name="serve_move_base" value="$(arg serve_move_base)"/>
      <!-- In lockstep its ROS time from the odometry, which diffbot_sim stamps with each /clock:
           no /clock into its process (diffbot_control/README.md) -->
      <param name="clock_from_odom" value="$(arg lockstep)"/>
    </node>
    <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="posture_controller"
          args="load diffbot_control/PostureControllerNodelet $(arg manager) --no-bond" output="screen"
          respawn="$(arg respawn_controller)" respawn_delay="0.5">
      <!-- The loader only asks the manager to load the nodelet and then waits: on wall time, so it
           does not subscribe /clock (with /use_sim_time true roscpp subscribes every node to it:
           at full lockstep speed tens of thousands of messages a second that it never uses). The
           loader hands its remappings on to the nodelet, where this one names nothing it uses. -->
      <remap from="/use_sim_time" to="/diffbot_nodelet_loader_wall_time"/>
      <param name="output" value="$(arg output)"/>
      <param name="serve_move_base" value="$(arg serve_move_base)"/>
    </node>

    <param name="robot_description"
           command="$(find diffbot_description)/scripts/diffbot_description.py --base-frame $(arg base_frame)"/>
    <group if="$(arg visualisation)">
      <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
      <node pkg="diffbot_bringup" type="path_publisher" name="path_publisher"/>
    </group>

    <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find diffbot_description)/rviz/diffbot.rviz">
      <remap from="/move_base_simple/goal" to="move_base_simple/goal"/>
    </node>

    <node if="$(arg record)" pkg="rosbag" type="record" name="record"
          args="-O $(arg results_dir)/diffbot.bag /clock odom joint_states wheel_cmd cmd_vel controller_state goal current_goal scenario_caption path tf tf_static go_to_pose/goal go_to_pose/result go_to_pose/feedback"/>
  </group>
</launch>
