# The message layer needs the DDS types (GUST_WITH_DDS).
if(NOT TARGET gust_msgs)
  return()
endif()
add_executable(gust_msgs_tests messages_test.cpp fields_test.cpp validate_test.cpp cdr_walk_test.cpp)
target_link_libraries(gust_msgs_tests PRIVATE gust_msgs fastrtps GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_msgs_tests)
