# gust_launch_lib: the supervisor with small /bin/sh processes, launch files.
if(TARGET gust_launch_lib)
  add_executable(gust_launch_tests supervisor_test.cpp launch_config_test.cpp)
  target_link_libraries(gust_launch_tests PRIVATE gust_launch_lib gust_core GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_launch_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_launch_tests PROPERTIES TIMEOUT 60)
endif()
