# The PX4 interface: frames, clock and offboard state machine (algorithm layer).
if(TARGET gust_px4_lib)
  add_executable(gust_px4_lib_tests frames_test.cpp px4_clock_test.cpp offboard_state_machine_test.cpp)
  target_link_libraries(gust_px4_lib_tests PRIVATE gust_px4_lib GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_px4_lib_tests)
endif()

# The converters, the PX4 types on the wire, Px4Component on a LockstepBus.
if(TARGET gust_px4_component)
  add_executable(gust_px4_component_tests converters_test.cpp px4_wire_test.cpp)
  target_link_libraries(gust_px4_component_tests PRIVATE gust_px4_component fastrtps GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_px4_component_tests)
endif()

# The PX4-like peer: PX4's topics and offboard logic around gust_sim's vehicle.
if(TARGET gust_px4_component AND TARGET gust_sim_component)
  add_library(gust_px4_peer_lib px4_peer.cpp)
  target_link_libraries(gust_px4_peer_lib PUBLIC gust_px4_component gust_sim_component PRIVATE gust_warnings)
  add_executable(gust_px4_component_lockstep_tests px4_component_test.cpp)
  target_link_libraries(gust_px4_component_lockstep_tests PRIVATE gust_px4_peer_lib GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_px4_component_lockstep_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_px4_component_lockstep_tests)
  # The peer as a process, for the flights over DDS (config/launch/px4_peer.yaml).
  add_executable(gust_px4_peer gust_px4_peer.cpp)
  target_link_libraries(gust_px4_peer PRIVATE gust_px4_peer_lib gust_dds gust_warnings)
endif()
