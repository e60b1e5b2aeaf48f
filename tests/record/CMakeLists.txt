add_executable(gust_bag_tests bag_test.cpp)
target_link_libraries(gust_bag_tests PRIVATE gust_record_lib SQLite::SQLite3 GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_bag_tests)

if(TARGET gust_record_component AND TARGET gust_sim_component AND TARGET gust_mapping_component
   AND TARGET gust_force_estimator_component)
  add_executable(gust_record_replay_tests record_replay_test.cpp)
  target_link_libraries(gust_record_replay_tests PRIVATE gust_record_component gust_sim_component
    gust_mapping_component gust_force_estimator_component GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_record_replay_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_record_replay_tests)
endif()

# gust_bag check and gust_replay on damaged bags, as processes (DDS domain 82).
if(TARGET gust_bag AND TARGET gust_replay)
  add_executable(gust_bag_tools_tests bag_tools_test.cpp)
  target_link_libraries(gust_bag_tools_tests PRIVATE gust_record_lib gust_msgs GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_bag_tools_tests PRIVATE GUST_BAG="$<TARGET_FILE:gust_bag>"
    GUST_REPLAY="$<TARGET_FILE:gust_replay>")
  add_dependencies(gust_bag_tools_tests gust_bag gust_replay)
  gtest_discover_tests(gust_bag_tools_tests PROPERTIES TIMEOUT 300)
endif()

# The MCAP writer and reader (no DDS).
add_executable(gust_mcap_tests mcap_test.cpp)
target_link_libraries(gust_mcap_tests PRIVATE gust_record_lib GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_mcap_tests)

