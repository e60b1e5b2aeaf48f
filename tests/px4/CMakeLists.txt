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
