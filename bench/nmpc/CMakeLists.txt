add_executable(gust_bench_nmpc bench_nmpc.cpp)
target_link_libraries(gust_bench_nmpc PRIVATE gust_nmpc_lib gust_warnings)
# The recorded QPs come from whole-stack lockstep flights (gust_closed_loop: every component).
if(TARGET gust_closed_loop)
  target_link_libraries(gust_bench_nmpc PRIVATE gust_closed_loop)
  target_compile_definitions(gust_bench_nmpc PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GUST_HAVE_CLOSED_LOOP=1)
endif()
