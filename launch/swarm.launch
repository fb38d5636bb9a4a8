<?xml version="1.0"?>
<!-- N quadcopters in one process (quadcopter_sim_swarm): vehicles uav0..uavN-1 on a
     grid, each with the single node's topics and services under /uavI/ (odom, imu,
     rotor_speeds, wind, external_wrench, sim/reset, sim/set_state; command/rotor_speeds
     without an in-process controller; with one, the controller node's setpoint, cmd_vel,
     cmd_vel_stamped, attitude_target, cmd_rotor_speeds and controller/arm|disarm),
     frames uavI/base_link, one /tf message per tf period for every vehicle, one
     MarkerArray (/swarm/markers) for every airframe. The vehicles stand on the ground
     until their controller is armed (the first input). Keys: config/swarm.yaml. -->
<launch>
  <arg name="count" default="4" doc="number of vehicles on the grid; empty when the config lists the vehicles by name"/>
  <arg name="spacing" default="2.0" doc="distance between neighbours on the grid [m]"/>
  <arg name="columns" default="0" doc="vehicles per row; 0 = a square grid"/>
  <arg name="controllers" default="true" doc="every vehicle flies with its in-process controller (/uavI/setpoint, cmd_vel, attitude_target, ...); false: rotor-speed commands from outside"/>
  <arg name="contacts" default="false" doc="detect vehicle-vehicle contacts"/>
  <arg name="contact_response" default="none" doc="none (count only), crash or push"/>
  <arg name="config" default="" doc="YAML file overriding config/default.yaml and config/swarm.yaml (e.g. vehicles, overrides)"/>
  <arg name="name" default="swarm" doc="name of the swarm node (its private namespace holds the parameters)"/>
  <arg name="nodelet" default="false" doc="run the swarm as a nodelet in its own manager"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/swarm.rviz, framed on the launched vehicles"/>
  <arg name="output" default="screen"/>
  <arg name="required" default="true" doc="shut the launch down when the swarm node ends"/>
  <arg name="record_outputs" default="" doc="path of a bag in which the swarm records every vehicle's outputs, losslessly at any real-time factor (parameter record/path); empty = off"/>
  <!-- Time (docs/time.md), as sim.launch. -->
  <arg name="publish_clock" default="false" doc="the swarm is the time source: publishes /clock, sets /use_sim_time"/>
  <arg name="real_time_factor" default="" doc="1 = real time; empty = as in the config"/>
  <arg name="lockstep" default="false" doc="advance one lockstep_period when every vehicle without a controller has its command (at least one needs controllers:=false or an override)"/>
  <arg name="start_paused" default="false" doc="start paused (services ~pause, ~unpause)"/>
  <arg name="clock_source" value="$(eval publish_clock or lockstep)"/>

  <param if="$(arg clock_source)" name="/use_sim_time" value="true"/>

  <arg name="type" value="$(eval 'nodelet' if nodelet else 'quadcopter_sim_swarm')"/>
  <arg name="pkg" value="$(eval 'nodelet' if nodelet else 'quadcopter_sim')"/>
  <arg name="args" value="$(eval 'load quadcopter_sim/SwarmNodelet ' + name + '_manager' if nodelet else '')"/>
  <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="$(arg name)_manager" args="manager"
        output="$(arg output)" required="$(arg required)"/>
  <node pkg="$(arg pkg)" type="$(arg type)" name="$(arg name)" args="$(arg args)" output="$(arg output)" required="$(arg required)">
    <rosparam command="load" file="$(find quadcopter_sim)/config/default.yaml"/>
    <rosparam command="load" ns="controller" file="$(find quadcopter_sim)/config/controller.yaml"/>
    <rosparam command="load" file="$(find quadcopter_sim)/config/swarm.yaml"/>
    <param if="$(eval str(arg('count')) != '')" name="grid/count" value="$(arg count)"/>
    <param name="grid/spacing" value="$(arg spacing)"/>
    <param name="grid/columns" value="$(arg columns)"/>
    <param name="controller/enabled" value="$(arg controllers)"/>
    <param name="contacts/enabled" value="$(arg contacts)"/>
    <param name="contacts/response" value="$(arg contact_response)"/>
    <param if="$(arg rviz)" name="markers/enabled" value="true"/>
    <param if="$(arg clock_source)" name="publish_clock" value="true"/>
    <param if="$(arg lockstep)" name="lockstep" value="true"/>
    <param if="$(arg start_paused)" name="start_paused" value="true"/>
    <param if="$(eval arg('real_time_factor') != '')" name="real_time_factor" value="$(arg real_time_factor)"/>
    <param if="$(eval arg('record_outputs') != '')" name="record/path" value="$(arg record_outputs)"/>
    <rosparam command="load" file="$(arg config)" if="$(eval arg('config') != '')"/>
  </node>

  <!-- rviz/swarm.rviz with the camera and the ground grid framing this swarm's vehicles
       (scripts/swarm_rviz reads the swarm's parameters). -->
  <node if="$(arg rviz)" pkg="quadcopter_sim" type="swarm_rviz" name="rviz_$(arg name)"
        args="--swarm /$(arg name) --config $(find quadcopter_sim)/rviz/swarm.rviz"/>
</launch>
