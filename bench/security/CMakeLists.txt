# DDS-Security overhead: two DdsBus participants in one process, plain and secure.
if(TARGET gust_dds AND TARGET gust_msgs)
  add_executable(gust_bench_security security_bench.cpp)
  target_link_libraries(gust_bench_security PRIVATE gust_dds gust_msgs gust_warnings)
  target_compile_definitions(gust_bench_security PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
