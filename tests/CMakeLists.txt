# Tests mirror components/: tests/<component>/. Every DDS test takes its own domain id
# (see tests/README.md) so `ctest -j2` never crosses traffic. tests/deploy: compose and
# the two-network-namespace flight.
foreach(c IN LISTS GUST_COMPONENTS ITEMS apps deploy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${c}/CMakeLists.txt)
    add_subdirectory(${c})
  endif()
endforeach()
