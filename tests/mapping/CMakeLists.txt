add_executable(gust_mapping_tests
  config_test.cpp
  builder_test.cpp
  view_test.cpp
  internals_test.cpp
  state_test.cpp
)
# internals_test.cpp checks the builder's private fast paths against OctoMap directly.
target_include_directories(gust_mapping_tests PRIVATE ${PROJECT_SOURCE_DIR}/components/mapping/src)
target_link_libraries(gust_mapping_tests PRIVATE gust_mapping_lib gust_occupancy_view GTest::gtest_main
  gust_warnings)
gtest_discover_tests(gust_mapping_tests)

# Against the simulator's world (ground truth from its geometry) when sim is built.
if(TARGET gust_sim_lib)
  add_executable(gust_mapping_sim_world_tests sim_world_test.cpp)
  target_link_libraries(gust_mapping_sim_world_tests PRIVATE gust_mapping_lib gust_sim_lib GTest::gtest_main
    gust_warnings)
  target_compile_definitions(gust_mapping_sim_world_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_mapping_sim_world_tests)
endif()

# The component (bus + messages): its state file across restarts, on a LockstepBus.
if(TARGET gust_mapping_component)
  add_executable(gust_mapping_component_tests component_state_test.cpp)
  target_link_libraries(gust_mapping_component_tests PRIVATE gust_mapping_component GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_mapping_component_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_mapping_component_tests)
endif()
