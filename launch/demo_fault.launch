<?xml version="1.0"?>
<!-- The fault demo (the demo script with its fault option, docs/faults.md): the demo mission of
     demo.launch with rotor 1 degraded to 70 % (efficiency 0.7: its thrust and drag
     coefficients times 0.7) from the start of the forward leg until the end, injected
     by the mission through the simulator's ~inject_fault. The reference controller is
     not told. After the fault the mission arrives within fault_position_tolerance and
     fault_yaw_tolerance (its P cascade has no integral action, so it holds a steady
     offset under the fault; docs/faults.md gives the figures). -->
<launch>
  <arg name="namespace" default="quadcopter" doc="namespace of the vehicle"/>
  <arg name="fault" default="rotor/1 efficiency 0.7" doc="the fault, &quot;TARGET TYPE [VALUE ...]&quot;"/>
  <arg name="fault_position_tolerance" default="0.8" doc="arrival tolerance after the fault [m] (the steady offset is 0.65 m)"/>
  <arg name="fault_yaw_tolerance" default="0.2" doc="arrival tolerance after the fault [rad] (the steady heading error is 0.136 rad)"/>
  <arg name="record" default="true" doc="record the mission with rosbag (with the faults topic)"/>
  <arg name="bag" default="$(env HOME)/.ros/quadcopter_sim_fault_mission.bag" doc="path of the recorded bag"/>
  <arg name="summary" default="" doc="file that receives the mission's one-line result"/>
  <arg name="required" default="true" doc="shut everything down when the mission ends"/>
  <arg name="rviz" default="false" doc="open rviz (the faulty rotor's disc is red)"/>

  <include file="$(find quadcopter_sim)/launch/demo.launch">
    <arg name="namespace" value="$(arg namespace)"/>
    <arg name="fault" value="$(arg fault)"/>
    <arg name="fault_position_tolerance" value="$(arg fault_position_tolerance)"/>
    <arg name="fault_yaw_tolerance" value="$(arg fault_yaw_tolerance)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="summary" value="$(arg summary)"/>
    <arg name="required" value="$(arg required)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
