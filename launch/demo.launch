<?xml version="1.0"?>
<!-- The demo mission: the simulator with the Table 1 defaults, the reference
     controller, a scripted mission (take off to 1 m, hold, move 2 m forward, turn
     90 deg, land; scripts/mission.py) and a bag of everything. Ends by itself when
     the mission is over. With `fault` (launch/demo_fault.launch, what the demo script runs with its fault option)
     the mission injects that fault at the start of the forward leg. -->
<launch>
  <arg name="namespace" default="quadcopter" doc="namespace of the vehicle"/>
  <arg name="config" default="" doc="YAML file overriding config/default.yaml"/>
  <arg name="controller_config" default="" doc="YAML file overriding config/controller.yaml"/>
  <arg name="record" default="true" doc="record the mission with rosbag"/>
  <arg name="bag" default="$(env HOME)/.ros/quadcopter_sim_mission.bag" doc="path of the recorded bag"/>
  <arg name="summary" default="" doc="file that receives the mission's one-line result"/>
  <arg name="required" default="true" doc="shut everything down when the mission ends"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/quadcopter.rviz"/>
  <arg name="fault" default="" doc="a fault injected at the start of the forward leg, &quot;TARGET TYPE [VALUE ...]&quot; (docs/faults.md); empty = none"/>
  <arg name="fault_position_tolerance" default="" doc="arrival tolerance after the fault [m]; empty = the mission's position_tolerance"/>
  <arg name="fault_yaw_tolerance" default="" doc="arrival tolerance after the fault [rad]; empty = the mission's yaw_tolerance"/>

  <include file="$(find quadcopter_sim)/launch/vehicle.launch">
    <arg name="namespace" value="$(arg namespace)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="controller_config" value="$(arg controller_config)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>

  <node ns="$(arg namespace)" pkg="quadcopter_sim" type="mission.py" name="mission" output="screen"
        required="$(arg required)">
    <param name="summary_file" value="$(arg summary)"/>
    <param name="fault" value="$(arg fault)"/>
    <param if="$(eval arg('fault_position_tolerance') != '')" name="fault_position_tolerance" type="double"
           value="$(arg fault_position_tolerance)"/>
    <param if="$(eval arg('fault_yaw_tolerance') != '')" name="fault_yaw_tolerance" type="double"
           value="$(arg fault_yaw_tolerance)"/>
  </node>

  <node if="$(arg record)" pkg="rosbag" type="record" name="record_mission"
        args="-O $(arg bag) /$(arg namespace)/odom /$(arg namespace)/imu /$(arg namespace)/rotor_speeds /$(arg namespace)/command/rotor_speeds /$(arg namespace)/setpoint /$(arg namespace)/faults /tf"/>
</launch>
