# Message descriptors, field lists and conversions on top of the generated types (none
# without GUST_WITH_DDS: then every component builds its algorithm library only).
if(NOT TARGET gust_idl)
  return()
endif()
add_library(gust_msgs src/messages.cpp src/px4_messages.cpp src/erased.cpp src/validate.cpp)
target_include_directories(gust_msgs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_msgs PUBLIC gust_idl gust_core yaml-cpp Eigen3::Eigen PRIVATE gust_warnings)
