# Tests mirror components/: tests/<component>/. Every DDS test takes its own domain id
# (see tests/README.md) so `ctest -j2` never crosses traffic. tests/deploy: compose and
# the two-network-namespace flight.
# gust_have_targets(VAR t1 t2 ...): VAR is ON when every target exists in this build.
function(gust_have_targets var)
  set(have ON)
  foreach(t IN LISTS ARGN)
    if(NOT TARGET ${t})
      set(have OFF)
    endif()
  endforeach()
  set(${var} ${have} PARENT_SCOPE)
endfunction()

foreach(c IN LISTS GUST_COMPONENTS ITEMS apps deploy security fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${c}/CMakeLists.txt)
    add_subdirectory(${c})
  endif()
endforeach()
