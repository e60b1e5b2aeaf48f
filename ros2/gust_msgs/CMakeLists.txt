# ROS 2 package gust_msgs (colcon build). Not part of Gust's own build: Gust has no ROS.
# The .msg files are generated from Gust's idl/ by scripts/gen-ros2-msgs.
cmake_minimum_required(VERSION 3.8)
project(gust_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

file(GLOB gust_msg_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS msg/*.msg)
rosidl_generate_interfaces(${PROJECT_NAME} ${gust_msg_files})

ament_export_dependencies(rosidl_default_runtime)
ament_package()
