# gust_ros2_bridge: standard ROS 2 messages <-> Gust topics, without ROS (issue 17).
#  - gust_ros2_bridge_lib: stamps, frames, PointCloud2 layouts, marker geometry, the config
#    (Eigen + gust_core + gust_viz_lib; no DDS, no bus).
#  - gust_ros2_idl: the standard ROS 2 messages (idl/ros2_standard_msgs.idl) by fastddsgen.
#  - gust_ros2_bridge_component: the bus side.
add_library(gust_ros2_bridge_lib
  src/bridge_config.cpp
  src/frames.cpp
  src/markers.cpp
  src/point_cloud2.cpp
  src/ros_time.cpp
)
target_include_directories(gust_ros2_bridge_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_ros2_bridge_lib PUBLIC Eigen3::Eigen gust_core gust_viz_lib PRIVATE gust_warnings)

set(GUST_ROS2_IDL ${CMAKE_CURRENT_SOURCE_DIR}/idl/ros2_standard_msgs.idl CACHE INTERNAL "standard ROS 2 messages IDL")
if(TARGET gust_msgs)
  gust_fastddsgen_library(gust_ros2_idl ${GUST_ROS2_IDL} ${CMAKE_CURRENT_BINARY_DIR}/generated)

  add_library(gust_ros2_bridge_component src/ros2_messages.cpp src/ros2_bridge_component.cpp)
  target_link_libraries(gust_ros2_bridge_component PUBLIC gust_ros2_bridge_lib gust_ros2_idl gust_msgs
    PRIVATE gust_warnings)
endif()
