# Fuzz harnesses (docs/fuzzing.md). The entry functions (<what>_entry.cpp, declared in
# entries.hpp) are a library of every full build: the normal build's regression test
# (tests/fuzz) runs the committed corpora and regressions through them; with GUST_FUZZ=ON
# (scripts/fuzz: clang, ASan + UBSan) each fuzz_<what>.cpp is a libFuzzer executable.
# gust_fuzz_seeds (normal build) writes the seed corpora from a recorded flight.
set(GUST_FUZZ_HARNESSES cdr config bag topic_yaml octree nmpc_input)
set(fuzz_deps gust_msgs gust_record_lib gust_record_component gust_occupancy_view gust_nmpc_component
    gust_launch_lib gust_sim_component gust_corridor_component gust_force_estimator_component
    gust_frontend_component gust_mapping_component gust_viz_lib gust_closed_loop)
foreach(t IN LISTS fuzz_deps)
  if(NOT TARGET ${t})
    return()  # a component subset (GUST_COMPONENTS): no harnesses
  endif()
endforeach()

set(entry_sources "")
foreach(h IN LISTS GUST_FUZZ_HARNESSES)
  list(APPEND entry_sources ${h}_entry.cpp)
endforeach()
add_library(gust_fuzz_entries ${entry_sources})
target_include_directories(gust_fuzz_entries PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gust_fuzz_entries PUBLIC ${fuzz_deps} PRIVATE gust_warnings)

add_executable(gust_fuzz_seeds make_seeds.cpp)
target_link_libraries(gust_fuzz_seeds PRIVATE gust_fuzz_entries gust_warnings)

if(GUST_FUZZ)
  foreach(h IN LISTS GUST_FUZZ_HARNESSES)
    add_executable(fuzz_${h} fuzz_${h}.cpp)
    target_link_libraries(fuzz_${h} PRIVATE gust_fuzz_entries gust_warnings)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
