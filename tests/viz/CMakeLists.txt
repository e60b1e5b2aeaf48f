# Viewer and report tests: the library (thinning, JSON, geometry, report), the server
# (HTTP + WebSocket with websocketpp's client), the component on a LockstepBus, and the
# browser test (headless Debian chromium via playwright-core) of gust_viz + the report page.
add_executable(gust_viz_tests json_test.cpp geometry_test.cpp scene_test.cpp report_test.cpp)
target_link_libraries(gust_viz_tests PRIVATE gust_viz_lib yaml-cpp GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_viz_tests)

add_executable(gust_viz_report_sample report_sample.cpp)
target_link_libraries(gust_viz_report_sample PRIVATE gust_viz_lib gust_warnings)

if(TARGET gust_viz_server)
  add_executable(gust_viz_server_tests server_test.cpp)
  set_target_properties(gust_viz_server_tests PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(gust_viz_server_tests SYSTEM PRIVATE ${GUST_VIZ_WS_INCLUDE_DIRS})
  target_compile_definitions(gust_viz_server_tests PRIVATE ASIO_STANDALONE)
  target_link_libraries(gust_viz_server_tests PRIVATE gust_viz_server GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_viz_server_tests PROPERTIES TIMEOUT 60)
endif()

if(TARGET gust_viz_component)
  add_executable(gust_viz_component_tests component_test.cpp)
  target_link_libraries(gust_viz_component_tests PRIVATE gust_viz_component gust_mapping_lib yaml-cpp
    GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_viz_component_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_viz_component_tests)
endif()

# Browser test: gust_viz in lockstep mode on wind_corridor, the page in headless chromium
# (playwright-core, installed by `npm ci` into this build folder, never the source tree),
# counts of the drawn scene, a screenshot, and the report page's figures.
find_program(GUST_CHROMIUM NAMES chromium chromium-browser)
find_program(GUST_NODE node)
if(TARGET gust_viz AND TARGET gust_viz_web AND GUST_CHROMIUM AND GUST_NODE AND GUST_NPM)
  set(browser_dir ${CMAKE_CURRENT_BINARY_DIR}/browser)
  file(MAKE_DIRECTORY ${browser_dir})
  add_custom_command(
    OUTPUT ${browser_dir}/node_modules/.gust_npm_ci
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/browser/package.json
            ${CMAKE_CURRENT_SOURCE_DIR}/browser/package-lock.json ${browser_dir}/
    COMMAND ${GUST_NPM} ci --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${browser_dir}/node_modules/.gust_npm_ci
    WORKING_DIRECTORY ${browser_dir}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/browser/package.json ${CMAKE_CURRENT_SOURCE_DIR}/browser/package-lock.json
    COMMENT "gust_viz browser test: npm ci (playwright-core)"
    VERBATIM)
  add_custom_command(
    OUTPUT ${browser_dir}/viz_browser_test.mjs
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/browser/viz_browser_test.mjs ${browser_dir}/
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/browser/viz_browser_test.mjs ${browser_dir}/node_modules/.gust_npm_ci
    VERBATIM)
  add_custom_target(gust_viz_browser_deps ALL
    DEPENDS ${browser_dir}/node_modules/.gust_npm_ci ${browser_dir}/viz_browser_test.mjs)
  add_test(NAME gust_viz.browser
    COMMAND ${GUST_NODE} ${browser_dir}/viz_browser_test.mjs
      --viz $<TARGET_FILE:gust_viz> --viz-config ${CMAKE_CURRENT_SOURCE_DIR}/browser/viz_test.yaml --report-sample $<TARGET_FILE:gust_viz_report_sample>
      --scenario ${CMAKE_SOURCE_DIR}/config/scenarios/wind_corridor.yaml --config-dir ${CMAKE_SOURCE_DIR}/config
      --web-dir ${GUST_VIZ_WEB_DIST} --chromium ${GUST_CHROMIUM} --out ${CMAKE_CURRENT_BINARY_DIR}/browser_out
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(gust_viz.browser PROPERTIES TIMEOUT 90)
else()
  message(STATUS "gust_viz: browser test skipped (needs gust_viz, the web build, chromium, node and npm)")
endif()

# gust_viz over DDS (domains 96-97): gust_topic publishes, /scene.json shows it.
if(TARGET gust_viz AND TARGET gust_topic)
  add_executable(gust_viz_dds_tests dds_test.cpp)
  target_link_libraries(gust_viz_dds_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_viz_dds_tests PRIVATE GUST_VIZ="$<TARGET_FILE:gust_viz>"
    GUST_TOPIC="$<TARGET_FILE:gust_topic>" GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_viz_dds_tests gust_viz gust_topic)
  gtest_discover_tests(gust_viz_dds_tests PROPERTIES TIMEOUT 90)
endif()
