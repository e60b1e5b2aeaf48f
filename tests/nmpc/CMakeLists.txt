add_executable(gust_nmpc_tests
  model_test.cpp
  qp_test.cpp
  frs_test.cpp
  nmpc_test.cpp
)
target_compile_definitions(gust_nmpc_tests PRIVATE GUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gust_nmpc_tests PRIVATE gust_nmpc_lib GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_nmpc_tests)

# Reference test against IPOPT (Debian coinor-libipopt-dev), only when it is installed.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
if(IPOPT_FOUND)
  add_executable(gust_nmpc_ipopt_tests ipopt_test.cpp)
  target_link_libraries(gust_nmpc_ipopt_tests PRIVATE gust_nmpc_lib PkgConfig::IPOPT
    GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_nmpc_ipopt_tests)
else()
  message(STATUS "ipopt not found: gust_nmpc_ipopt_tests skipped")
endif()
