# ROS 2 on the wire (issue 17): ros2/gust_msgs, gust_ros2_bridge, and a peer of another DDS
# vendor (Cyclone DDS). DDS domain ids 120-129 (tests/README.md).

# The bridge's algorithms (no DDS), then everything that needs the DDS types.
add_executable(gust_ros2_bridge_lib_tests ros2_bridge_lib_test.cpp)
target_link_libraries(gust_ros2_bridge_lib_tests PRIVATE gust_ros2_bridge_lib GTest::gtest_main gust_warnings)
target_compile_definitions(gust_ros2_bridge_lib_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(gust_ros2_bridge_lib_tests)
if(NOT TARGET gust_msgs)
  return()
endif()

# ros2/gust_msgs is generated from idl/ and checked in: it must be up to date.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(FATAL_ERROR "tests/ros2_bridge needs python3 for scripts/gen-ros2-msgs: run scripts/setup")
endif()
add_test(NAME Ros2GustMsgs.CheckedInFilesAreUpToDateWithTheIdl
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/gen-ros2-msgs --check)

# The shipped .msg files as ROS 2 puts them on the wire (gust_msgs::msg::dds_::<Type>_),
# compiled with fastddsgen here and with Cyclone's idlc for the peer below.
file(GLOB GUST_ROS2_MSG_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/ros2/gust_msgs/msg/*.msg)
set(GUST_ROS2_WIRE_DIR ${CMAKE_CURRENT_BINARY_DIR}/gust_msgs_wire)
set(GUST_ROS2_WIRE_IDL ${GUST_ROS2_WIRE_DIR}/gust_msgs_wire.idl)
file(MAKE_DIRECTORY ${GUST_ROS2_WIRE_DIR})
add_custom_command(
  OUTPUT ${GUST_ROS2_WIRE_IDL}
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/gen-ros2-msgs --dds-idl ${GUST_ROS2_WIRE_IDL}
  DEPENDS ${GUST_ROS2_MSG_FILES} ${CMAKE_SOURCE_DIR}/scripts/gen-ros2-msgs
  COMMENT "gen-ros2-msgs: ros2/gust_msgs/msg as ROS 2 puts it on the wire"
  VERBATIM)
gust_fastddsgen_library(gust_ros2_wire_types ${GUST_ROS2_WIRE_IDL} ${GUST_ROS2_WIRE_DIR})

add_executable(gust_ros2_msgs_tests gust_msgs_layout_test.cpp)
target_link_libraries(gust_ros2_msgs_tests PRIVATE gust_msgs gust_ros2_wire_types fastrtps GTest::gtest_main
  gust_warnings)
gtest_discover_tests(gust_ros2_msgs_tests)


add_executable(gust_ros2_bridge_component_tests ros2_bridge_component_test.cpp)
target_link_libraries(gust_ros2_bridge_component_tests PRIVATE gust_ros2_bridge_component GTest::gtest_main
  gust_warnings)
gtest_discover_tests(gust_ros2_bridge_component_tests)

# The Cyclone DDS peer: a second vendor, types from Cyclone's idlc on the same IDL.
find_package(CycloneDDS CONFIG QUIET)
if(NOT CycloneDDS_FOUND)
  message(FATAL_ERROR "tests/ros2_bridge needs Cyclone DDS for its second-vendor peer (Debian cyclonedds-dev and "
                      "cyclonedds-tools): run scripts/setup")
endif()
enable_language(C)
idlc_generate(TARGET gust_cyclone_types FILES ${GUST_ROS2_IDL} ${GUST_ROS2_WIRE_IDL} NO_TYPE_INFO)
add_executable(gust_test_cyclone_peer cyclone_peer.c)
target_link_libraries(gust_test_cyclone_peer PRIVATE gust_cyclone_types CycloneDDS::ddsc)
target_compile_options(gust_test_cyclone_peer PRIVATE -Wall -Wextra $<$<BOOL:${GUST_WERROR}>:-Werror>)

add_executable(gust_cyclone_peer_tests cyclone_peer_test.cpp)
target_link_libraries(gust_cyclone_peer_tests PRIVATE gust_ros2_bridge_component gust_dds GTest::gtest_main
  gust_warnings)
target_compile_definitions(gust_cyclone_peer_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  GUST_CYCLONE_PEER="$<TARGET_FILE:gust_test_cyclone_peer>" GUST_ROS2_BRIDGE="$<TARGET_FILE:gust_ros2_bridge>")
add_dependencies(gust_cyclone_peer_tests gust_test_cyclone_peer gust_ros2_bridge)
gtest_discover_tests(gust_cyclone_peer_tests PROPERTIES TIMEOUT 90)
