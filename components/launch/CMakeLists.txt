# Process supervisor for launch files (config/launch/*.yaml): no DDS, any executable.
# apps/gust_launch.cpp wraps it.
add_library(gust_launch_lib
  src/launch_config.cpp
  src/supervisor.cpp
)
target_include_directories(gust_launch_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_launch_lib PUBLIC gust_core PRIVATE yaml-cpp gust_warnings)
