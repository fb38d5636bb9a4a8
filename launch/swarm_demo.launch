<?xml version="1.0"?>
<!-- The swarm demo (scripts/demo with the swarm option and N): launch/swarm.launch with `count`
     vehicles on a grid, each flown by its in-process controller, counting contacts,
     recording every vehicle's outputs into one bag (the swarm's own recording), and
     the mission scripts/swarm_demo.py: take off, fly to a ring, hold, fly back, land.
     Ends by itself when the mission is over (the bag is complete once the swarm has
     stopped); scripts/plot_swarm then draws the top view. -->
<launch>
  <arg name="count" default="16" doc="number of vehicles (uav0..uavN-1 on a square grid)"/>
  <arg name="spacing" default="2.0" doc="distance between neighbours on the grid [m]"/>
  <arg name="altitude" default="2.5" doc="height of the ring above the start positions [m]"/>
  <arg name="record_outputs" default="$(env HOME)/.ros/quadcopter_sim_swarm_demo.bag" doc="the swarm's own recording; empty = off"/>
  <arg name="summary" default="" doc="file that receives the mission's summary"/>
  <arg name="results" default="" doc="JSON file with the start and formation points and the figures (for plot_swarm)"/>
  <arg name="required" default="true" doc="shut everything down when the mission or the swarm ends"/>
  <arg name="output" default="log"/>
  <arg name="rviz" default="false"/>

  <include file="$(find quadcopter_sim)/launch/swarm.launch">
    <arg name="count" value="$(arg count)"/>
    <arg name="spacing" value="$(arg spacing)"/>
    <arg name="controllers" value="true"/>
    <arg name="contacts" value="true"/>
    <arg name="contact_response" value="none"/>
    <arg name="record_outputs" value="$(arg record_outputs)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="required" value="$(arg required)"/>
  </include>

  <node pkg="quadcopter_sim" type="swarm_demo.py" name="swarm_demo" output="screen" required="$(arg required)">
    <param name="swarm" value="/swarm"/>
    <param name="altitude" value="$(arg altitude)"/>
    <param name="summary_file" value="$(arg summary)"/>
    <param name="results_file" value="$(arg results)"/>
  </node>
</launch>
