# The flight-controller interface: PX4 over uXRCE-DDS. Algorithm layer (frames, the PX4
# clock, the offboard state machine: Eigen + plain types) and, with the DDS types, the
# message converters and Px4Component (gust_px4).
add_library(gust_px4_lib src/px4_clock.cpp src/offboard_state_machine.cpp)
target_include_directories(gust_px4_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_px4_lib PUBLIC gust_core Eigen3::Eigen PRIVATE gust_warnings)

if(TARGET gust_msgs)
  add_library(gust_px4_component src/converters.cpp src/px4_component.cpp)
  target_include_directories(gust_px4_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_px4_component PUBLIC gust_px4_lib gust_msgs PRIVATE gust_warnings)
endif()
