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

# gust_sim over DDS: SIM_FINISHED always arrives (domains 30-31).
if(TARGET gust_sim)
  add_executable(gust_sim_process_tests sim_process_test.cpp)
  target_link_libraries(gust_sim_process_tests PRIVATE gust_dds gust_msgs GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_sim_process_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    GUST_SIM="$<TARGET_FILE:gust_sim>")
  add_dependencies(gust_sim_process_tests gust_sim)
  gtest_discover_tests(gust_sim_process_tests PROPERTIES TIMEOUT 180)
endif()

# gust_sim against rogue setpoint writers over DDS (domain 32, tests/README.md).
if(TARGET gust_sim AND TARGET gust_topic)
  add_executable(gust_sim_dds_tests sim_dds_test.cpp)
  target_link_libraries(gust_sim_dds_tests PRIVATE gust_dds gust_msgs GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_sim_dds_tests PRIVATE GUST_SIM="$<TARGET_FILE:gust_sim>"
    GUST_TOPIC="$<TARGET_FILE:gust_topic>" GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_sim_dds_tests gust_sim gust_topic)
  gtest_discover_tests(gust_sim_dds_tests PROPERTIES TIMEOUT 120)
endif()
