# Benchmarks: executables gust_bench_<name> whose last stdout line is one JSON object of
# figures. They never pass or fail on time; scripts/bench runs them all.
# bench/<component>/ builds only when that component is in GUST_COMPONENTS.
file(GLOB GUST_BENCH_SUBDIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d IN LISTS GUST_BENCH_SUBDIRS)
  get_filename_component(n ${d} NAME)
  if(n IN_LIST GUST_ALL_COMPONENTS AND NOT n IN_LIST GUST_COMPONENTS)
    continue()
  endif()
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
