add_executable(gust_core_tests config_test.cpp dead_band_test.cpp wire_naming_test.cpp)
target_link_libraries(gust_core_tests PRIVATE gust_core GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_core_tests)

if(TARGET gust_msgs)
  add_executable(gust_bus_tests lockstep_bus_test.cpp)
  target_link_libraries(gust_bus_tests PRIVATE gust_core gust_msgs GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_bus_tests)

  add_executable(gust_test_dds_peer dds_peer.cpp)
  target_link_libraries(gust_test_dds_peer PRIVATE gust_dds gust_msgs gust_warnings)

  add_executable(gust_dds_tests dds_bus_test.cpp)
  target_link_libraries(gust_dds_tests PRIVATE gust_dds gust_msgs GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_dds_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    GUST_DDS_PEER="$<TARGET_FILE:gust_test_dds_peer>")
  add_dependencies(gust_dds_tests gust_test_dds_peer)
  gtest_discover_tests(gust_dds_tests PROPERTIES TIMEOUT 60)
endif()
