<library path="lib/libquadcopter_sim_nodelets">
  <class name="quadcopter_sim/SimulatorNodelet" type="quadcopter_sim::ros_adapter::SimulatorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The quadcopter simulator (the class of quadcopter_sim_node) as a nodelet.</description>
  </class>
  <class name="quadcopter_sim/ControllerNodelet" type="quadcopter_sim::ros_adapter::ControllerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The reference controller (the class of quadcopter_sim_controller) as a nodelet.</description>
  </class>
  <class name="quadcopter_sim/SwarmNodelet" type="quadcopter_sim::ros_adapter::SwarmNodelet"
         base_class_type="nodelet::Nodelet">
    <description>N simulated quadcopters in one loop (the class of quadcopter_sim_swarm) as a nodelet.</description>
  </class>
</library>
