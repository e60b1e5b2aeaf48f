# Fuzz harnesses (docs/fuzzing.md). The entry functions (<what>_entry.cpp, declared in
# entries.hpp) are libraries of every full build, each linking only what its harness
# parses: the normal build's regression test (tests/fuzz) runs the committed corpora and
# regressions through them; with GUST_FUZZ=ON (scripts/fuzz: clang, ASan + UBSan) each
# fuzz_<what>.cpp is a libFuzzer executable. gust_fuzz_seeds (normal build) writes the
# seed corpora from a recorded flight.
set(GUST_FUZZ_HARNESSES cdr config bag topic_yaml octree nmpc_input)
set(deps_cdr gust_msgs)
set(deps_topic_yaml gust_msgs)
set(deps_bag gust_record_lib gust_record_component)
set(deps_octree gust_occupancy_view)
set(deps_nmpc_input gust_nmpc_component)
set(deps_config gust_corridor_component gust_force_estimator_component gust_frontend_component
    gust_mapping_component gust_nmpc_component gust_record_component gust_sim_component gust_viz_lib
    gust_launch_lib gust_closed_loop)
foreach(h IN LISTS GUST_FUZZ_HARNESSES)
  foreach(t IN LISTS deps_${h})
    if(NOT TARGET ${t})
      return()  # a component subset (GUST_COMPONENTS): no harnesses
    endif()
  endforeach()
endforeach()

add_library(gust_fuzz_common message_types.cpp)
target_include_directories(gust_fuzz_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gust_fuzz_common PUBLIC gust_msgs PRIVATE gust_warnings)
set(all_entries "")
foreach(h IN LISTS GUST_FUZZ_HARNESSES)
  add_library(gust_fuzz_${h}_entry ${h}_entry.cpp)
  target_link_libraries(gust_fuzz_${h}_entry PUBLIC gust_fuzz_common ${deps_${h}} PRIVATE gust_warnings)
  list(APPEND all_entries gust_fuzz_${h}_entry)
endforeach()
# Every entry (the regression test, the seed generator).
add_library(gust_fuzz_entries INTERFACE)
target_link_libraries(gust_fuzz_entries INTERFACE ${all_entries})

add_executable(gust_fuzz_seeds make_seeds.cpp)
target_link_libraries(gust_fuzz_seeds PRIVATE gust_fuzz_entries gust_warnings)

if(GUST_FUZZ)
  foreach(h IN LISTS GUST_FUZZ_HARNESSES)
    add_executable(fuzz_${h} fuzz_${h}.cpp)
    target_link_libraries(fuzz_${h} PRIVATE gust_fuzz_${h}_entry gust_warnings)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
