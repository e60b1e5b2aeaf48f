add_executable(gust_frontend_tests
  double_integrator_test.cpp
  options_test.cpp
  path_test.cpp
  search_test.cpp
  occupancy_checker_test.cpp
  state_machine_test.cpp
)
# forest_map.hpp builds real OccupancyViews through the mapping pipeline (MapBuilder).
target_link_libraries(gust_frontend_tests PRIVATE gust_frontend_lib gust_mapping_lib
  GTest::gtest_main gust_warnings)
# The shipped config/frontend.yaml is loaded by a test.
target_compile_definitions(gust_frontend_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(gust_frontend_tests)

# The clearance rule against the corridor library's own check (issue 16).
if(TARGET gust_corridor_lib)
  add_executable(gust_frontend_clearance_tests clearance_property_test.cpp)
  target_link_libraries(gust_frontend_clearance_tests PRIVATE gust_frontend_lib gust_corridor_lib
    gust_mapping_lib GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_frontend_clearance_tests PROPERTIES TIMEOUT 300)
endif()

if(TARGET gust_frontend_component)
  add_executable(gust_frontend_component_tests component_test.cpp)
  target_link_libraries(gust_frontend_component_tests PRIVATE gust_frontend_component gust_mapping_lib
    GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_frontend_component_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_frontend_component_tests)
endif()

# gust_frontend as a process (DDS domain ids 60-64).
if(TARGET gust_frontend AND TARGET gust_topic)
  add_executable(gust_frontend_app_tests frontend_app_test.cpp)
  target_link_libraries(gust_frontend_app_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_frontend_app_tests PRIVATE GUST_FRONTEND="$<TARGET_FILE:gust_frontend>"
    GUST_TOPIC="$<TARGET_FILE:gust_topic>" GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_frontend_app_tests gust_frontend gust_topic)
  gtest_discover_tests(gust_frontend_app_tests PROPERTIES TIMEOUT 90)
endif()
