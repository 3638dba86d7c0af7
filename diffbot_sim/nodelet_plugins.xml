<library path="lib/libdiffbot_sim_nodelet">
  <class name="diffbot_sim/SimNodelet" type="diffbot_sim::SimNodelet" base_class_type="nodelet::Nodelet">
    <description>The diffbot simulator (one robot or a fleet) in a nodelet manager; parameters as diffbot_sim_node.</description>
  </class>
</library>
