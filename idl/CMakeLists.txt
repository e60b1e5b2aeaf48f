# DDS types: C++ generated from the IDL at build time with fastddsgen. The generated
# code is a library of its own, compiled without the project's warning flags.
set(GUST_IDL_FILES common sensors estimation map planning control sim flight_controller px4)
set(GUST_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${GUST_IDL_OUT})  # fastddsgen fails if -d does not exist

set(idl_inputs "")
set(idl_sources "")
foreach(name IN LISTS GUST_IDL_FILES)
  list(APPEND idl_inputs ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  foreach(suffix .cxx PubSubTypes.cxx TypeObject.cxx)
    list(APPEND idl_sources ${GUST_IDL_OUT}/${name}${suffix})
  endforeach()
endforeach()

add_custom_command(
  OUTPUT ${idl_sources}
  COMMAND ${FASTDDSGEN} -typeobject -cs -replace -d ${GUST_IDL_OUT} -I ${CMAKE_CURRENT_SOURCE_DIR}
          ${idl_inputs}
  DEPENDS ${idl_inputs}
  WORKING_DIRECTORY ${GUST_IDL_OUT}
  COMMENT "fastddsgen: generating C++ for the Gust IDL types"
  VERBATIM)

add_library(gust_idl ${idl_sources})
target_include_directories(gust_idl SYSTEM PUBLIC ${GUST_IDL_OUT})
target_link_libraries(gust_idl PUBLIC fastcdr fastrtps)
# clang in C++20 mode rejects Fast DDS 2.9's headers (fastcdr/Cdr.h compares a uint8_t with
# an enum while fastrtps/types/TypesBase.h declares a template operator==: ambiguous with
# C++20's reversed candidates); the generated code is C++11 and compiles as C++17.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set_target_properties(gust_idl PROPERTIES CXX_STANDARD 17)
endif()

# gust_fastddsgen_library(NAME IDL_FILE OUT_DIR): a library of the C++ fastddsgen makes of
# one more IDL file (without type objects; the ROS 2 types of components/ros2_bridge and
# tests/ros2_bridge), compiled as gust_idl is.
function(gust_fastddsgen_library name idl out)
  get_filename_component(base ${idl} NAME_WE)
  file(MAKE_DIRECTORY ${out})
  set(sources ${out}/${base}.cxx ${out}/${base}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${sources}
    COMMAND ${FASTDDSGEN} -cs -replace -d ${out} ${idl}
    DEPENDS ${idl}
    WORKING_DIRECTORY ${out}
    COMMENT "fastddsgen: ${base}.idl"
    VERBATIM)
  add_library(${name} ${sources})
  target_include_directories(${name} SYSTEM PUBLIC ${out})
  target_link_libraries(${name} PUBLIC fastcdr fastrtps)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set_target_properties(${name} PROPERTIES CXX_STANDARD 17)
  endif()
endfunction()
