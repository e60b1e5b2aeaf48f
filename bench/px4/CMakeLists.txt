# Added latency through gust_px4 (Px4Component between a PX4 side and a Gust side, over DDS).
if(TARGET gust_px4_component AND TARGET gust_dds)
  add_executable(gust_bench_px4 px4_bench.cpp)
  target_link_libraries(gust_bench_px4 PRIVATE gust_px4_component gust_dds gust_warnings)
  target_compile_definitions(gust_bench_px4 PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
