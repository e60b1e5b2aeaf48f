add_executable(gust_nmpc_tests
  model_test.cpp
  qp_test.cpp
  frs_test.cpp
  nmpc_test.cpp
)
target_compile_definitions(gust_nmpc_tests PRIVATE GUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gust_nmpc_tests PRIVATE gust_nmpc_lib GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_nmpc_tests)
