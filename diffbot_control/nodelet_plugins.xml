<library path="lib/libdiffbot_control_nodelet">
  <class name="diffbot_control/PostureControllerNodelet" type="diffbot_control::PostureControllerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The posture controller (one robot or a fleet) in a nodelet manager; parameters as posture_controller_node.</description>
  </class>
</library>
