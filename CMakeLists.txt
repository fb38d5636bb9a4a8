cmake_minimum_required(VERSION 3.10)
project(quadcopter_sim)

# scripts/test and scripts/demo are the repository's developer commands (they set up
# and build a workspace), not tools of the installed package.
#catkin_lint: ignore uninstalled_script

# Optimised by default: a simulator built without optimisation is ten times slower.
# Only when no build type is given, and only for this package's targets (directory
# scope, not the cache): under catkin_make every package of the workspace shares one
# CMake cache, and the build type chosen for the workspace stays as it is.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  message(STATUS "${PROJECT_NAME}: no CMAKE_BUILD_TYPE given; its targets are built with -O3 -DNDEBUG (as Release)")
  add_compile_options(-O3 -DNDEBUG)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
add_compile_options(-Wall -Wextra -Wpedantic)
option(${PROJECT_NAME}_WERROR "Treat warnings as errors (the test command turns this on)" OFF)
if(${PROJECT_NAME}_WERROR)
  add_compile_options(-Werror)
endif()
# Off by default: binaries for this machine's CPU only, and with FMA the last bits of
# the results differ from the portable build (docs/benchmarks.md).
option(${PROJECT_NAME}_NATIVE "Optimise for the CPU of the build machine (-march=native)" OFF)
if(${PROJECT_NAME}_NATIVE)
  add_compile_options(-march=native)
endif()
# Sanitizers for every target of the package, e.g. -Dquadcopter_sim_SANITIZE="address;undefined"
# (docs/reliability.md). Empty (the default): none.
set(${PROJECT_NAME}_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address;undefined")
if(${PROJECT_NAME}_SANITIZE)
  string(REPLACE ";" "," _sanitizers "${${PROJECT_NAME}_SANITIZE}")
  add_compile_options(-fsanitize=${_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  link_libraries(-fsanitize=${_sanitizers})
endif()

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs
  diagnostic_updater
  dynamic_reconfigure
  geometry_msgs
  message_generation
  nav_msgs
  nodelet
  pluginlib
  rosbag
  roscpp
  rosgraph_msgs
  sensor_msgs
  std_msgs
  std_srvs
  tf2_eigen
  tf2_msgs
  tf2_ros
  visualization_msgs
)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
# yaml-cpp's CMake config names an imported target only; catkin_package() exports a
# DEPENDS entry through <name>_INCLUDE_DIRS and <name>_LIBRARIES, so give it the file.
find_library(yaml-cpp_LIBRARIES NAMES yaml-cpp REQUIRED)
set(yaml-cpp_INCLUDE_DIRS ${YAML_CPP_INCLUDE_DIR})
find_package(Boost REQUIRED COMPONENTS program_options)
# GeographicLib: the WGS-84 <-> local ENU conversion of the core (src/core/geodetic.cpp).
# Debian's libgeographiclib-dev installs its FindGeographicLib.cmake in this directory,
# outside CMake's module path; without it, find_package falls back to the CMake config
# that an upstream install of GeographicLib provides. Both set GeographicLib_INCLUDE_DIRS
# and GeographicLib_LIBRARIES.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

add_message_files(FILES AttitudeTarget.msg FaultEntry.msg FaultState.msg RotorSpeeds.msg)
add_service_files(FILES InjectFault.srv SetState.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)
# Run-time knobs; their defaults come from config/*.yaml (the parameter tables).
generate_dynamic_reconfigure_options(cfg/SimulatorReconfigure.cfg cfg/ControllerReconfigure.cfg)

# Everything the installed headers and libraries need (include/quadcopter_sim/ros/*/*.h:
# diagnostic_updater and its messages, the message packages, rosbag for bag_writer.h,
# tf2_ros and tf2_msgs, yaml-cpp for the offline library), so a package that uses them
# needs only find_package(catkin REQUIRED COMPONENTS quadcopter_sim).
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_offline ${PROJECT_NAME}_ros
  CATKIN_DEPENDS
    diagnostic_msgs
    diagnostic_updater
    dynamic_reconfigure
    geometry_msgs
    message_runtime
    nav_msgs
    nodelet
    rosbag
    roscpp
    rosgraph_msgs
    sensor_msgs
    std_msgs
    std_srvs
    tf2_msgs
    tf2_ros
    visualization_msgs
  DEPENDS EIGEN3 GeographicLib yaml-cpp
)

include_directories(include)
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})

# ---------------------------------------------------------------------------
# The ROS-free physics core: Eigen, GeographicLib (geodetic.cpp) and the standard library.
add_library(${PROJECT_NAME}_core
  src/core/baro_model.cpp
  src/core/contacts.cpp
  src/core/controller.cpp
  src/core/external_clock_schedule.cpp
  src/core/faults.cpp
  src/core/flight_controller.cpp
  src/core/gaussian_noise.cpp
  src/core/geodetic.cpp
  src/core/gnss_model.cpp
  src/core/imu_model.cpp
  src/core/mag_model.cpp
  src/core/noise_processes.cpp
  src/core/output_schedule.cpp
  src/core/parameters.cpp
  src/core/progress_line.cpp
  src/core/range_model.cpp
  src/core/rotation.cpp
  src/core/sensor_mount.cpp
  src/core/sensor_suite.cpp
  src/core/simulator.cpp
  src/core/state.cpp
  src/core/swarm.cpp
  src/core/vehicle.cpp
  src/core/wall_clock_schedule.cpp
)
target_link_libraries(${PROJECT_NAME}_core ${GeographicLib_LIBRARIES})

# ---------------------------------------------------------------------------
# The ROS layer: parameter loading, message conversions, the node class.
add_library(${PROJECT_NAME}_ros
  # config/: parameter tables, loaders and validation, dynamic_reconfigure
  src/ros/config/controller_config.cpp
  src/ros/config/controller_reconfigure.cpp
  src/ros/config/fault_config.cpp
  src/ros/config/node_parameters.cpp
  src/ros/config/parameter_table.cpp
  src/ros/config/simulator_config.cpp
  src/ros/config/simulator_reconfigure.cpp
  src/ros/config/swarm_config.cpp
  # engine/: the physics thread, its input queue and the pacers (when a step runs)
  src/ros/engine/engine.cpp
  src/ros/engine/external_clock_pacer.cpp
  src/ros/engine/lockstep_pacer.cpp
  src/ros/engine/pacer_factory.cpp
  src/ros/engine/swarm_step_hook.cpp
  src/ros/engine/wall_clock_pacer.cpp
  # interface/: the rules every front end shares: message decoding, services, diagnostics
  src/ros/interface/conversions.cpp
  src/ros/interface/engine_diagnostics.cpp
  src/ros/interface/input_decoders.cpp
  src/ros/interface/named_log.cpp
  src/ros/interface/swarm_inputs.cpp
  src/ros/interface/vehicle_description.cpp
  src/ros/interface/vehicle_services.cpp
  # nodes/: the front ends: simulator, swarm and controller nodes
  src/ros/nodes/controller_node.cpp
  src/ros/nodes/simulator_node.cpp
  src/ros/nodes/swarm_node.cpp
  # sinks/: where outputs go: publishers, the bag sink and writer, the own recording, markers
  src/ros/sinks/bag_sink.cpp
  src/ros/sinks/bag_writer.cpp
  src/ros/sinks/direct_publisher.cpp
  src/ros/sinks/markers.cpp
  src/ros/sinks/own_recording.cpp
  src/ros/sinks/ros_publisher_sink.cpp
  src/ros/sinks/threaded_sink.cpp
)
target_link_libraries(${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_ros ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

add_executable(${PROJECT_NAME}_node src/ros/nodes/simulator_node_main.cpp)
target_link_libraries(${PROJECT_NAME}_node ${PROJECT_NAME}_ros ${catkin_LIBRARIES})

# The swarm: N vehicles in one process, one physics thread (in-process controllers, contacts).
add_executable(${PROJECT_NAME}_swarm src/ros/nodes/swarm_node_main.cpp)
target_link_libraries(${PROJECT_NAME}_swarm ${PROJECT_NAME}_ros ${catkin_LIBRARIES})

# The reference controller: odom + setpoint in, rotor speed commands out.
add_executable(${PROJECT_NAME}_controller src/ros/nodes/controller_node_main.cpp)
target_link_libraries(${PROJECT_NAME}_controller ${PROJECT_NAME}_ros ${catkin_LIBRARIES})

# The simulator and the controller as nodelets (nodelet_plugins.xml), wrapping the same classes.
add_library(${PROJECT_NAME}_nodelets
  src/ros/nodes/controller_nodelet.cpp
  src/ros/nodes/simulator_nodelet.cpp
  src/ros/nodes/swarm_nodelet.cpp
)
target_link_libraries(${PROJECT_NAME}_nodelets ${PROJECT_NAME}_ros ${catkin_LIBRARIES})

# Offline: commands from a bag or CSV in, outputs into a bag (the package's own bag
# writer or rosbag::Bag); YAML parameter files.
add_library(${PROJECT_NAME}_offline
  src/ros/config/yaml_parameters.cpp
  src/ros/offline/offline.cpp
  src/ros/offline/offline_cli.cpp
)
target_link_libraries(${PROJECT_NAME}_offline ${PROJECT_NAME}_ros ${catkin_LIBRARIES} ${Boost_LIBRARIES} yaml-cpp)
add_dependencies(${PROJECT_NAME}_offline ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

add_executable(${PROJECT_NAME}_offline_tool src/ros/offline/offline_main.cpp)
set_target_properties(${PROJECT_NAME}_offline_tool PROPERTIES OUTPUT_NAME ${PROJECT_NAME}_offline)
target_link_libraries(${PROJECT_NAME}_offline_tool ${PROJECT_NAME}_offline ${catkin_LIBRARIES} ${Boost_LIBRARIES})
# The same for a swarm: every vehicle's commands from one bag, every vehicle's outputs into one.
add_executable(${PROJECT_NAME}_swarm_offline src/ros/offline/swarm_offline_main.cpp)
target_link_libraries(${PROJECT_NAME}_swarm_offline ${PROJECT_NAME}_offline ${catkin_LIBRARIES} ${Boost_LIBRARIES})

# The parameter tables of docs/parameters.md, written from the code's tables.
add_executable(${PROJECT_NAME}_parameter_docs src/ros/config/parameter_docs_main.cpp)
target_link_libraries(${PROJECT_NAME}_parameter_docs ${PROJECT_NAME}_ros ${catkin_LIBRARIES})

# ---------------------------------------------------------------------------
install(TARGETS ${PROJECT_NAME}_controller ${PROJECT_NAME}_core ${PROJECT_NAME}_node ${PROJECT_NAME}_nodelets ${PROJECT_NAME}_offline ${PROJECT_NAME}_offline_tool ${PROJECT_NAME}_parameter_docs ${PROJECT_NAME}_ros ${PROJECT_NAME}_swarm ${PROJECT_NAME}_swarm_offline
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
)
catkin_install_python(PROGRAMS scripts/manoeuvre.py scripts/mission.py scripts/plot_bag scripts/plot_swarm
  scripts/swarm_demo.py scripts/swarm_rviz
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY config launch rviz
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
)
install(FILES nodelet_plugins.xml
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
)

# ---------------------------------------------------------------------------
# Benchmarks (benchmark/run; docs/benchmarks.md): a target when Google Benchmark is
# installed, built on request (make quadcopter_sim_core_benchmark), never run by the tests.
# The ROS floor of the node's CPU figure (benchmark/node_benchmark.py --floor): a
# minimal roscpp node with the node's outputs and no physics. Built on request (make
# quadcopter_sim_ros_floor); a developer tool, not installed.
#catkin_lint: ignore_once uninstalled_target
add_executable(${PROJECT_NAME}_ros_floor EXCLUDE_FROM_ALL benchmark/ros_floor.cpp)
target_link_libraries(${PROJECT_NAME}_ros_floor ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_ros_floor ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
# A consumer of every vehicle's /tf and odom for benchmark/swarm.py --subscribe. Built
# on request (make quadcopter_sim_swarm_subscriber); a developer tool, not installed.
#catkin_lint: ignore_once uninstalled_target
add_executable(${PROJECT_NAME}_swarm_subscriber EXCLUDE_FROM_ALL benchmark/swarm_subscriber.cpp)
target_link_libraries(${PROJECT_NAME}_swarm_subscriber ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_swarm_subscriber ${catkin_EXPORTED_TARGETS})
find_package(benchmark QUIET)
if(benchmark_FOUND)
  # A developer tool, not part of the installed package.
  #catkin_lint: ignore uninstalled_target
  add_executable(${PROJECT_NAME}_core_benchmark EXCLUDE_FROM_ALL benchmark/core_benchmark.cpp)
  target_link_libraries(${PROJECT_NAME}_core_benchmark ${PROJECT_NAME}_core benchmark::benchmark)
  # The swarm's contact search: the core's grid hash against a nanoflann k-d tree.
  #catkin_lint: ignore_once uninstalled_target
  add_executable(${PROJECT_NAME}_contact_benchmark EXCLUDE_FROM_ALL benchmark/contact_benchmark.cpp)
  target_link_libraries(${PROJECT_NAME}_contact_benchmark ${PROJECT_NAME}_core benchmark::benchmark)
endif()

# ---------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_core
    test/core/main.cpp
    test/core/test_parameters.cpp
    test/core/test_rotation.cpp
    test/core/test_dynamics.cpp
    test/core/test_simulator.cpp
    test/core/test_euler_lagrange.cpp
    test/core/test_faults.cpp
    test/core/test_rotor_faults.cpp
    test/core/test_controller.cpp
    test/core/test_flight_controller.cpp
    test/core/test_baro_model.cpp
    test/core/test_imu_model.cpp
    test/core/test_random.cpp
    test/core/test_gnss_model.cpp
    test/core/test_mag_model.cpp
    test/core/test_range_model.cpp
    test/core/test_sensor_mount.cpp
    test/core/test_sensor_suite.cpp
    test/core/test_sensor_faults.cpp
    test/core/test_contacts.cpp
    test/core/test_swarm.cpp
    test/core/test_output_schedule.cpp
    test/core/test_progress_line.cpp
    test/core/test_vehicle.cpp
    test/core/test_external_clock_schedule.cpp
    test/core/test_wall_clock_schedule.cpp
  )
  target_link_libraries(test_core ${PROJECT_NAME}_core)

  # The ROS layer's pure functions, without a master.
  catkin_add_gtest(test_ros_units
    test/core/main.cpp
    test/ros/test_controller_config.cpp
    test/ros/test_bag_writer.cpp
    test/ros/test_conversions.cpp
    test/ros/test_engine_units.cpp
    test/ros/test_input_decoders.cpp
    test/ros/test_lateness.cpp
    test/ros/test_markers.cpp
    test/ros/test_parameter_table.cpp
    test/ros/test_reconfigure.cpp
    test/ros/test_sensor_runs.cpp
    test/ros/test_services_units.cpp
    test/ros/test_simulator_config.cpp
    test/ros/test_offline_swarm.cpp
    test/ros/test_offline_units.cpp
    test/ros/test_swarm_config.cpp
    test/ros/test_threaded_sink.cpp
    test/ros/test_vehicle_description.cpp
  )
  target_compile_definitions(test_ros_units PRIVATE QUADCOPTER_SIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_ros_units ${PROJECT_NAME}_offline ${PROJECT_NAME}_ros ${catkin_LIBRARIES})

  # The node, through rostest.
  find_package(rostest REQUIRED)
  add_executable(test_node_behaviour EXCLUDE_FROM_ALL test/ros/test_node_behaviour.cpp)
  target_link_libraries(test_node_behaviour ${PROJECT_NAME}_ros ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(test_node_behaviour ${PROJECT_NAME}_node)
  add_dependencies(tests test_node_behaviour)
  # Every integration test of the node runs with both dynamics models.
  foreach(model newton_euler euler_lagrange)
    foreach(scenario hover hover_heavy fall fall_no_drag ground signs heading commands sim_clock)
      add_rostest(test/ros/${scenario}.test ARGS model:=${model} DEPENDENCIES test_node_behaviour)
    endforeach()
  endforeach()
  # DirectPublisher against ros::Publisher, in one process (test/ros/test_direct_publisher.cpp).
  add_executable(test_direct_publisher EXCLUDE_FROM_ALL test/ros/test_direct_publisher.cpp)
  target_link_libraries(test_direct_publisher ${PROJECT_NAME}_ros ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(tests test_direct_publisher)
  add_rostest(test/ros/direct_publisher.test DEPENDENCIES test_direct_publisher)
  add_executable(test_time_control EXCLUDE_FROM_ALL test/ros/test_time_control.cpp)
  target_link_libraries(test_time_control ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(test_time_control ${PROJECT_NAME}_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_dependencies(tests test_time_control)
  foreach(model newton_euler euler_lagrange)
    foreach(scenario rtf1 rtf10 pause reset lockstep disturbances)
      add_rostest(test/ros/${scenario}.test ARGS model:=${model} DEPENDENCIES test_time_control)
    endforeach()
    add_rostest(test/ros/lockstep_offline.test ARGS model:=${model} DEPENDENCIES test_lockstep_offline)
    # time_lossless.test (every output topic recorded by rosbag for 60 s of simulated
    # time at the default fast factor, nothing lost) is not a run_tests target: catkin
    # runs two tests at a time, and whether rosbag keeps up depends on the rest of the
    # machine's load, so scripts/test runs it alone after the others (docs/time.md).
    # The node's own recording (record/path) at factor 100 holds every message.
    add_rostest(test/ros/own_recording.test ARGS model:=${model} DEPENDENCIES ${PROJECT_NAME}_node)
    foreach(scenario time_suspended time_clock_jump)
      add_rostest(test/ros/${scenario}.test ARGS model:=${model} DEPENDENCIES ${PROJECT_NAME}_node)
    endforeach()
  endforeach()
  # The same suspension at factor 2 on the wall clock: the stamps stay increasing (the
  # pacer's rule, not the model's: one model).
  add_rostest(test/ros/time_suspended_fast.test DEPENDENCIES ${PROJECT_NAME}_node)
  # /clock at a factor of 1000 within clock_wall_rate (the pacer's rule too).
  add_rostest(test/ros/time_clock_bound.test DEPENDENCIES test_time_control)
  # Lockstep with /clock thinned: one /clock per period.
  add_rostest(test/ros/time_lockstep_clock.test DEPENDENCIES test_time_control)
  add_executable(test_lockstep_offline EXCLUDE_FROM_ALL test/ros/test_lockstep_offline.cpp)
  target_compile_definitions(test_lockstep_offline PRIVATE
    QUADCOPTER_SIM_OFFLINE_BINARY="$<TARGET_FILE:${PROJECT_NAME}_offline_tool>")
  target_link_libraries(test_lockstep_offline ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(test_lockstep_offline ${PROJECT_NAME}_node ${PROJECT_NAME}_offline_tool
    ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_dependencies(tests test_lockstep_offline)
  add_rostest(test/ros/bad_parameters.test DEPENDENCIES ${PROJECT_NAME}_node)
  add_rostest(test/ros/defaults.test DEPENDENCIES ${PROJECT_NAME}_node)
  add_rostest(test/ros/sensors.test DEPENDENCIES ${PROJECT_NAME}_node)
  add_rostest(test/ros/faults.test DEPENDENCIES ${PROJECT_NAME}_node ${PROJECT_NAME}_swarm)
  add_rostest(test/ros/reconfigure.test DEPENDENCIES ${PROJECT_NAME}_node ${PROJECT_NAME}_controller)
  # Reliability: a flood of commands, diagnostics, bad service requests, a soak run
  # (docs/reliability.md).
  add_executable(test_reliability EXCLUDE_FROM_ALL test/ros/test_reliability.cpp)
  target_link_libraries(test_reliability ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(test_reliability ${PROJECT_NAME}_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_dependencies(tests test_reliability)
  foreach(model newton_euler euler_lagrange)
    add_rostest(test/ros/diagnostics.test ARGS model:=${model} DEPENDENCIES test_reliability)
  endforeach()
  foreach(scenario flood service_input)
    add_rostest(test/ros/${scenario}.test DEPENDENCIES test_reliability)
  endforeach()
  # test/ros/soak.test is run by hand (docs/reliability.md): at the lossless factor it
  # needs an otherwise idle machine, which the parallel test run is not.
  # The reference controller, the demo mission, plot_bag and several vehicles
  # (Python tests; each has a time limit and wall-clock deadlines on every wait).
  foreach(scenario controller_takeoff controller_bad_parameters demo_mission demo_fault_mission plot_bag multi_vehicle)
    add_rostest(test/ros/${scenario}.test DEPENDENCIES ${PROJECT_NAME}_node ${PROJECT_NAME}_controller)
  endforeach()
  # Each command level of the controller, and arming (test/ros/test_levels.py).
  foreach(scenario velocity attitude body_rates rotor_speeds arming)
    add_rostest(test/ros/levels_${scenario}.test DEPENDENCIES ${PROJECT_NAME}_node ${PROJECT_NAME}_controller)
  endforeach()
  # The swarm node: 20 vehicles in lockstep against a single node, real time, contacts,
  # bad per-vehicle parameters, the command levels and per-vehicle wind, one vehicle paused, a mixed swarm
  # (external and in-process controllers) in lockstep.
  foreach(model newton_euler euler_lagrange)
    add_rostest(test/ros/swarm_lockstep.test ARGS model:=${model} DEPENDENCIES ${PROJECT_NAME}_node ${PROJECT_NAME}_swarm)
  endforeach()
  # The swarm offline reproduces the swarm node in lockstep, byte for byte.
  foreach(model newton_euler euler_lagrange)
    add_rostest(test/ros/swarm_lockstep_offline.test ARGS model:=${model}
      DEPENDENCIES ${PROJECT_NAME}_swarm ${PROJECT_NAME}_swarm_offline)
  endforeach()
  foreach(scenario real_time nodelet crash push bad_parameters fleet levels mixed_lockstep pause pause_lockstep)
    add_rostest(test/ros/swarm_${scenario}.test DEPENDENCIES ${PROJECT_NAME}_swarm ${PROJECT_NAME}_nodelets)
  endforeach()
  # The swarm's own recording (every vehicle in one bag, nothing lost at factor 100); the
  # swarm demo's mission on 4 vehicles, and its top view from that recording; the rviz
  # view framed on the launched swarm.
  add_rostest(test/ros/swarm_own_recording.test DEPENDENCIES ${PROJECT_NAME}_swarm)
  add_rostest(test/ros/swarm_demo.test DEPENDENCIES ${PROJECT_NAME}_swarm)
  add_rostest(test/ros/swarm_rviz.test)
  # The nodelet build flies the same take-off.
  add_rostest(test/ros/nodelet_takeoff.test DEPENDENCIES ${PROJECT_NAME}_nodelets)
endif()
