<?xml version="1.0"?>
<!-- One fleet split over two swarm processes under one ROS master: both read the same
     fleet (grid/count vehicles uav0..uavN-1, the same grid) and each runs the vehicles
     its select/ keys give it, here by index range: swarm_a the first half, swarm_b the
     rest. Topics, services and frames are those of one swarm (/uavI/..., uavI/base_link,
     one tf tree), so users see one fleet. Split by name instead with select/name_prefix
     (e.g. a fleet of alpha_* and bravo_* vehicles).

     On several machines: declare them with <machine name="m1" address="..." env-loader="..."/>
     and add machine="m1" to each swarm node; every process needs the package
     installed and the same ROS_MASTER_URI. Contacts are found only between the vehicles
     of one process, not across processes. -->
<launch>
  <arg name="count" default="8" doc="vehicles of the whole fleet"/>
  <arg name="spacing" default="2.0" doc="distance between neighbours on the grid [m]"/>
  <arg name="controllers" default="true" doc="every vehicle flies with its in-process controller"/>
  <arg name="output" default="screen"/>
  <arg name="half" value="$(eval int(arg('count')) // 2)"/>

  <node pkg="quadcopter_sim" type="quadcopter_sim_swarm" name="swarm_a" output="$(arg output)" required="true">
    <rosparam command="load" file="$(find quadcopter_sim)/config/default.yaml"/>
    <rosparam command="load" ns="controller" file="$(find quadcopter_sim)/config/controller.yaml"/>
    <rosparam command="load" file="$(find quadcopter_sim)/config/swarm.yaml"/>
    <param name="grid/count" value="$(arg count)"/>
    <param name="grid/spacing" value="$(arg spacing)"/>
    <param name="controller/enabled" value="$(arg controllers)"/>
    <param name="select/first" value="0"/>
    <param name="select/count" value="$(arg half)"/>
  </node>
  <node pkg="quadcopter_sim" type="quadcopter_sim_swarm" name="swarm_b" output="$(arg output)" required="true">
    <rosparam command="load" file="$(find quadcopter_sim)/config/default.yaml"/>
    <rosparam command="load" ns="controller" file="$(find quadcopter_sim)/config/controller.yaml"/>
    <rosparam command="load" file="$(find quadcopter_sim)/config/swarm.yaml"/>
    <param name="grid/count" value="$(arg count)"/>
    <param name="grid/spacing" value="$(arg spacing)"/>
    <param name="controller/enabled" value="$(arg controllers)"/>
    <param name="select/first" value="$(arg half)"/>
  </node>
</launch>
