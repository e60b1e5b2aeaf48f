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
