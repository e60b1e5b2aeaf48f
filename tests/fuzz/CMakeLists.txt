# The fuzz harnesses' entry functions (fuzz/) in the normal build, without libFuzzer: every
# seed of fuzz/corpus/<harness>/ and every crasher of fuzz/regressions/<harness>/.
if(TARGET gust_fuzz_entries)
  add_executable(gust_fuzz_regression_tests fuzz_regression_test.cpp)
  target_link_libraries(gust_fuzz_regression_tests PRIVATE gust_fuzz_entries GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_fuzz_regression_tests PRIVATE GUST_FUZZ_DIR="${PROJECT_SOURCE_DIR}/fuzz")
  gtest_discover_tests(gust_fuzz_regression_tests PROPERTIES TIMEOUT 300)
endif()
