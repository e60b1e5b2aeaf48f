add_executable(gust_bag_tests bag_test.cpp)
target_link_libraries(gust_bag_tests PRIVATE gust_record_lib SQLite::SQLite3 GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_bag_tests)

if(TARGET gust_record_component AND TARGET gust_sim_component AND TARGET gust_mapping_component
   AND TARGET gust_force_estimator_component)
  add_executable(gust_record_replay_tests record_replay_test.cpp)
  target_link_libraries(gust_record_replay_tests PRIVATE gust_record_component gust_sim_component
    gust_mapping_component gust_force_estimator_component GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_record_replay_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_record_replay_tests)
endif()

# gust_bag check and gust_replay on damaged bags, as processes (DDS domain 82).
if(TARGET gust_bag AND TARGET gust_replay)
  add_executable(gust_bag_tools_tests bag_tools_test.cpp)
  target_link_libraries(gust_bag_tools_tests PRIVATE gust_record_lib gust_msgs GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_bag_tools_tests PRIVATE GUST_BAG="$<TARGET_FILE:gust_bag>"
    GUST_REPLAY="$<TARGET_FILE:gust_replay>")
  add_dependencies(gust_bag_tools_tests gust_bag gust_replay)
  gtest_discover_tests(gust_bag_tools_tests PROPERTIES TIMEOUT 300)
endif()

# The MCAP writer and reader (no DDS).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GUST_TEST_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(GUST_TEST_LZ4 REQUIRED IMPORTED_TARGET liblz4)
add_executable(gust_mcap_tests mcap_test.cpp)
target_link_libraries(gust_mcap_tests PRIVATE gust_record_lib PkgConfig::GUST_TEST_ZSTD PkgConfig::GUST_TEST_LZ4
  GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_mcap_tests)

# MCAP through the programs (one test on DDS domain 84), and the reference reader: @mcap/core in node, installed by
# `npm ci` from tests/record/mcap_reader/package-lock.json into this build folder (never
# the source tree). Without node and npm the McapReference tests fail, naming what is
# missing (they never skip).
if(TARGET gust_bag AND TARGET gust_replay AND TARGET gust_record AND TARGET gust_sim AND TARGET gust_closed_loop)
  find_program(GUST_NODE node)
  find_program(GUST_NPM npm)
  set(mcap_reader_src ${CMAKE_CURRENT_SOURCE_DIR}/mcap_reader)
  set(mcap_reader_dir ${CMAKE_CURRENT_BINARY_DIR}/mcap_reader)
  add_executable(gust_mcap_tools_tests mcap_tools_test.cpp)
  target_link_libraries(gust_mcap_tools_tests PRIVATE gust_record_lib gust_record_component gust_closed_loop gust_msgs
    GTest::gtest_main gust_warnings)
  add_dependencies(gust_mcap_tools_tests gust_bag gust_replay gust_record gust_sim)
  if(GUST_NODE AND GUST_NPM)
    file(MAKE_DIRECTORY ${mcap_reader_dir})
    add_custom_command(
      OUTPUT ${mcap_reader_dir}/node_modules/.gust_npm_ci
      COMMAND ${CMAKE_COMMAND} -E copy ${mcap_reader_src}/package.json ${mcap_reader_src}/package-lock.json
              ${mcap_reader_dir}/
      COMMAND ${GUST_NPM} ci --no-audit --no-fund --loglevel=error
      COMMAND ${CMAKE_COMMAND} -E touch ${mcap_reader_dir}/node_modules/.gust_npm_ci
      WORKING_DIRECTORY ${mcap_reader_dir}
      DEPENDS ${mcap_reader_src}/package.json ${mcap_reader_src}/package-lock.json
      COMMENT "MCAP reference reader test: npm ci (@mcap/core)"
      VERBATIM)
    add_custom_command(
      OUTPUT ${mcap_reader_dir}/check_mcap.mjs
      COMMAND ${CMAKE_COMMAND} -E copy ${mcap_reader_src}/check_mcap.mjs ${mcap_reader_dir}/
      DEPENDS ${mcap_reader_src}/check_mcap.mjs ${mcap_reader_dir}/node_modules/.gust_npm_ci
      VERBATIM)
    add_custom_target(gust_mcap_reader_deps ALL
      DEPENDS ${mcap_reader_dir}/node_modules/.gust_npm_ci ${mcap_reader_dir}/check_mcap.mjs)
    add_dependencies(gust_mcap_tools_tests gust_mcap_reader_deps)
    set(mcap_node ${GUST_NODE})
  else()
    message(WARNING "MCAP reference reader: node or npm not found: the McapReference tests will fail (install nodejs and npm, scripts/setup)")
    set(mcap_node "")
  endif()
  target_compile_definitions(gust_mcap_tools_tests PRIVATE GUST_BAG="$<TARGET_FILE:gust_bag>"
    GUST_REPLAY="$<TARGET_FILE:gust_replay>" GUST_RECORD="$<TARGET_FILE:gust_record>" GUST_SIM="$<TARGET_FILE:gust_sim>"
    GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GUST_NODE="${mcap_node}" GUST_MCAP_READER="${mcap_reader_dir}/check_mcap.mjs")
  gtest_discover_tests(gust_mcap_tools_tests PROPERTIES TIMEOUT 300)
endif()
