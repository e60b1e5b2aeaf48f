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

# The stack over DDS in real time through gust_px4 and the peer (domains 110-111), under
# the real-time flights' resource lock (tests/launch).
set(GUST_PX4_FLIGHT_APPS gust_launch gust_px4 gust_mapping gust_force_estimator gust_frontend gust_corridor gust_nmpc
  gust_topic)
gust_have_targets(GUST_HAVE_PX4_FLIGHT ${GUST_PX4_FLIGHT_APPS} gust_px4_peer)
if(GUST_HAVE_PX4_FLIGHT)
  add_executable(gust_px4_flight_tests px4_flight_test.cpp)
  target_link_libraries(gust_px4_flight_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_px4_flight_tests PRIVATE GUST_LAUNCH="$<TARGET_FILE:gust_launch>"
    GUST_PX4_PEER="$<TARGET_FILE:gust_px4_peer>" GUST_TOPIC="$<TARGET_FILE:gust_topic>"
    GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_px4_flight_tests ${GUST_PX4_FLIGHT_APPS} gust_px4_peer)
  gtest_discover_tests(gust_px4_flight_tests PROPERTIES TIMEOUT 240 RESOURCE_LOCK gust_realtime_flight)
endif()
