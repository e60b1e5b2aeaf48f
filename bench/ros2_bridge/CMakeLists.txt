# The latency gust_ros2_bridge adds over DDS (three participants in one process).
if(TARGET gust_ros2_bridge_component AND TARGET gust_dds)
  add_executable(gust_bench_ros2_bridge ros2_bridge_bench.cpp)
  target_link_libraries(gust_bench_ros2_bridge PRIVATE gust_ros2_bridge_component gust_dds gust_warnings)
  target_compile_definitions(gust_bench_ros2_bridge PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
