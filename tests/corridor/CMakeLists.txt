add_executable(gust_corridor_tests
  options_test.cpp
  polyhedron_test.cpp
  mvie_test.cpp
  polytope_builder_test.cpp
  corridor_builder_test.cpp
)
target_compile_definitions(gust_corridor_tests PRIVATE GUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gust_corridor_tests PRIVATE gust_corridor_lib GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_corridor_tests)

# The component on a LockstepBus, with maps from a real MapBuilder.
if(TARGET gust_corridor_component AND TARGET gust_mapping_lib)
  add_executable(gust_corridor_component_tests component_test.cpp)
  target_compile_definitions(gust_corridor_component_tests PRIVATE GUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(gust_corridor_component_tests PRIVATE gust_corridor_component gust_mapping_lib
    GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_corridor_component_tests)
endif()
