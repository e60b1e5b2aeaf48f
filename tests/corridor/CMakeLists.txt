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

# gust_corridor across processes (DDS domain ids 65-69).
if(TARGET gust_corridor AND TARGET gust_topic)
  add_executable(gust_corridor_app_tests corridor_app_test.cpp)
  target_link_libraries(gust_corridor_app_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_corridor_app_tests PRIVATE GUST_CORRIDOR="$<TARGET_FILE:gust_corridor>"
    GUST_TOPIC="$<TARGET_FILE:gust_topic>" GUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(gust_corridor_app_tests gust_corridor gust_topic)
  gtest_discover_tests(gust_corridor_app_tests PROPERTIES TIMEOUT 90)
endif()
