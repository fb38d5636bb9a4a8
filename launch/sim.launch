<?xml version="1.0"?>
<!-- The simulator with the Table 1 defaults, optionally recording a bag. -->
<launch>
  <!-- A YAML file of parameters to override the defaults of config/default.yaml. -->
  <arg name="config" default="" doc="YAML file with parameters that override config/default.yaml"/>
  <arg name="namespace" default="quadcopter" doc="namespace of the vehicle's topics"/>
  <arg name="world_frame" default="" doc="tf frame of the world (ENU); empty = as in the config"/>
  <arg name="base_frame" default="" doc="tf frame of the body (FLU); empty = as in the config"/>
  <arg name="model" default="" doc="newton_euler or euler_lagrange; empty = as in the config"/>
  <arg name="record" default="false" doc="record odom, imu, rotor speeds, commands and tf with rosbag"/>
  <arg name="bag" default="$(env HOME)/.ros/quadcopter_sim.bag" doc="path of the recorded bag"/>
  <arg name="record_outputs" default="" doc="path of a bag in which the simulator records its own outputs, losslessly at any real-time factor (parameter record/path); empty = off"/>
  <arg name="output" default="screen"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/quadcopter.rviz (tf, odometry trail, airframe markers)"/>
  <!-- Time (docs/time.md). -->
  <arg name="publish_clock" default="false" doc="the simulator is the time source: publishes /clock, sets /use_sim_time"/>
  <arg name="real_time_factor" default="" doc="1 = real time, 10 = ten times faster, 0 = as fast as possible without losing messages; empty = as in the config"/>
  <arg name="lockstep" default="false" doc="advance one lockstep_period per command (sets publish_clock too)"/>
  <arg name="start_paused" default="false" doc="start paused (services ~pause, ~unpause)"/>
  <arg name="clock_wall_rate" default="10000" doc="/clock faster than real time: at most this many messages per wall second (in lockstep one per period); 0 = every clock_rate step; a config file's value wins"/>
  <arg name="clock_source" value="$(eval publish_clock or lockstep)"/>

  <param if="$(arg clock_source)" name="/use_sim_time" value="true"/>

  <group ns="$(arg namespace)">
    <node pkg="quadcopter_sim" type="quadcopter_sim_node" name="sim" output="$(arg output)" required="true">
      <rosparam command="load" file="$(find quadcopter_sim)/config/default.yaml"/>
      <rosparam subst_value="true">clock_wall_rate: $(arg clock_wall_rate)</rosparam>
      <rosparam command="load" file="$(arg config)" if="$(eval arg('config') != '')"/>
      <param if="$(eval arg('world_frame') != '')" name="world_frame" value="$(arg world_frame)"/>
      <param if="$(eval arg('base_frame') != '')" name="base_frame" value="$(arg base_frame)"/>
      <param if="$(eval arg('model') != '')" name="model" value="$(arg model)"/>
      <param if="$(arg rviz)" name="markers/enabled" value="true"/>
      <param if="$(arg clock_source)" name="publish_clock" value="true"/>
      <param if="$(arg lockstep)" name="lockstep" value="true"/>
      <param if="$(arg start_paused)" name="start_paused" value="true"/>
      <param if="$(eval arg('real_time_factor') != '')" name="real_time_factor" value="$(arg real_time_factor)"/>
      <param if="$(eval arg('record_outputs') != '')" name="record/path" value="$(arg record_outputs)"/>
    </node>
  </group>

  <node if="$(arg record)" pkg="rosbag" type="record" name="record_$(arg namespace)"
        args="-O $(arg bag) /$(arg namespace)/odom /$(arg namespace)/imu /$(arg namespace)/rotor_speeds /$(arg namespace)/command/rotor_speeds /tf"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz_$(arg namespace)"
        args="-d $(find quadcopter_sim)/rviz/quadcopter.rviz"/>
</launch>
