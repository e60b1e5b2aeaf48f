add_executable(gust_force_estimator_tests
  estimator_test.cpp
  factors_test.cpp
  force_statistics_test.cpp
)
target_link_libraries(gust_force_estimator_tests PRIVATE gust_force_estimator_lib
  GTest::gtest_main gust_warnings)
target_compile_definitions(gust_force_estimator_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(gust_force_estimator_tests)

# Closed-loop runs on the simulator (needs the sim component folder).
if(TARGET gust_force_estimator_sim)
  add_executable(gust_force_estimator_sim_tests sim_test.cpp)
  target_link_libraries(gust_force_estimator_sim_tests PRIVATE gust_force_estimator_sim
    GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_force_estimator_sim_tests PROPERTIES TIMEOUT 120)
endif()

# The component on a LockstepBus with the simulator component.
if(TARGET gust_force_estimator_component AND TARGET gust_sim_component)
  add_executable(gust_force_estimator_component_tests component_test.cpp)
  target_link_libraries(gust_force_estimator_component_tests PRIVATE gust_force_estimator_component
    gust_sim_component GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_force_estimator_component_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_force_estimator_component_tests PROPERTIES TIMEOUT 120)
endif()

# gust_sim + gust_force_estimator + gust_topic as processes (DDS domains 50-59).
if(TARGET gust_force_estimator AND TARGET gust_sim AND TARGET gust_topic)
  add_executable(gust_force_estimator_process_tests process_test.cpp)
  target_link_libraries(gust_force_estimator_process_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_force_estimator_process_tests PRIVATE
    GUST_FORCE_ESTIMATOR="$<TARGET_FILE:gust_force_estimator>" GUST_SIM="$<TARGET_FILE:gust_sim>"
    GUST_TOPIC="$<TARGET_FILE:gust_topic>" GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_force_estimator_process_tests gust_force_estimator gust_sim gust_topic)
  gtest_discover_tests(gust_force_estimator_process_tests PROPERTIES TIMEOUT 90)
endif()
