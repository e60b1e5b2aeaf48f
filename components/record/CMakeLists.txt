# Record and replay. gust_record_lib: the bag file format (SQLite, CDR bytes; no DDS).
# gust_record_component: Recorder and Replayer on the Bus (needs the message types).
add_library(gust_record_lib src/bag.cpp)
target_include_directories(gust_record_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_record_lib PUBLIC gust_core PRIVATE SQLite::SQLite3 gust_warnings)

if(TARGET gust_msgs)
  add_library(gust_record_component src/bag_check.cpp src/recorder.cpp src/replayer.cpp)
  target_include_directories(gust_record_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_record_component PUBLIC gust_record_lib gust_msgs PRIVATE gust_warnings)
endif()
