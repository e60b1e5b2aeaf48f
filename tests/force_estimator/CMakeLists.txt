add_executable(gust_force_estimator_tests
  estimator_test.cpp
  factors_test.cpp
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
