# Benchmarks: executables gust_bench_<name> whose last stdout line is one JSON object of
# figures. They never pass or fail on time; scripts/bench runs them all.
file(GLOB GUST_BENCH_SUBDIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d IN LISTS GUST_BENCH_SUBDIRS)
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
