add_executable(gust_sim_tests
  autopilot_test.cpp
  force_field_test.cpp
  quadrotor_test.cpp
  scenario_test.cpp
  sensors_test.cpp
  setpoint_guard_test.cpp
  simulator_test.cpp
  world_test.cpp
)
target_link_libraries(gust_sim_tests PRIVATE gust_sim_lib GTest::gtest_main gust_warnings)
# The shipped scenario files are loaded by the tests.
target_compile_definitions(gust_sim_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(gust_sim_tests)

if(TARGET gust_sim_component)
  add_executable(gust_sim_component_tests sim_component_test.cpp)
  target_link_libraries(gust_sim_component_tests PRIVATE gust_sim_component GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_sim_component_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_sim_component_tests)
endif()
