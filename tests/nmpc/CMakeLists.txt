add_executable(gust_nmpc_tests
  model_test.cpp
  qp_test.cpp
)
target_link_libraries(gust_nmpc_tests PRIVATE gust_nmpc_lib GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_nmpc_tests)
