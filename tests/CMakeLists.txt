# Tests mirror components/: tests/<component>/. Every DDS test takes its own domain id
# (see tests/README.md) so `ctest -j2` never crosses traffic.
foreach(c IN LISTS GUST_COMPONENTS ITEMS apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${c}/CMakeLists.txt)
    add_subdirectory(${c})
  endif()
endforeach()
