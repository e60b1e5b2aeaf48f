# Viewer (gust_viz) and results report.
#  - gust_viz_lib: scene model, thinning, JSON updates, polytope/ellipsoid geometry, the
#    HTML report (Eigen + gust_core; no DDS, no bus).
#  - gust_viz_server: HTTP + WebSocket server (websocketpp + standalone asio, Debian
#    libwebsocketpp-dev + libasio-dev). websocketpp 0.8.2 does not compile as C++20
#    (template-id constructors), so this one library is C++17; its header hides it.
#  - gust_viz_component: the bus side (only with the DDS types).
#  - gust_viz_web: the page (web/, three.js + vite) built into <build>/web/dist when npm
#    is found.
add_library(gust_viz_lib
  src/geometry.cpp
  src/json.cpp
  src/report.cpp
  src/scene.cpp
  src/scene_options.cpp
)
target_include_directories(gust_viz_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_viz_lib PUBLIC Eigen3::Eigen gust_core PRIVATE gust_warnings)

find_package(websocketpp CONFIG QUIET)
find_path(GUST_ASIO_INCLUDE_DIR asio.hpp)
if(websocketpp_FOUND AND GUST_ASIO_INCLUDE_DIR)
  add_library(gust_viz_server src/server.cpp)
  set_target_properties(gust_viz_server PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(gust_viz_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(gust_viz_server SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${GUST_ASIO_INCLUDE_DIR})
  target_compile_definitions(gust_viz_server PRIVATE ASIO_STANDALONE)
  target_link_libraries(gust_viz_server PUBLIC Threads::Threads PRIVATE gust_warnings)
  # For tests that drive the server with websocketpp's client.
  set(GUST_VIZ_WS_INCLUDE_DIRS ${WEBSOCKETPP_INCLUDE_DIR} ${GUST_ASIO_INCLUDE_DIR} CACHE INTERNAL "")

  if(TARGET gust_msgs)
    add_library(gust_viz_component src/viz_component.cpp)
    target_include_directories(gust_viz_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(gust_viz_component PUBLIC gust_viz_lib gust_viz_server gust_msgs gust_occupancy_view
      PRIVATE gust_warnings)
  endif()
else()
  message(STATUS "gust_viz: websocketpp or asio headers not found (libwebsocketpp-dev, libasio-dev): no server, no gust_viz")
endif()

# The web page: copy web/ into the build folder, `npm ci` there (node_modules never in the
# source tree), `npm run build` -> <build>/web/dist. Re-runs when a web source changes.
option(GUST_BUILD_WEB "Build the gust_viz web page with npm (needs the npm registry or a cache)" ON)
find_program(GUST_NPM npm)
set(GUST_VIZ_WEB_SRC ${CMAKE_SOURCE_DIR}/web)
set(GUST_VIZ_WEB_BUILD ${CMAKE_BINARY_DIR}/web)
set(GUST_VIZ_WEB_DIST ${GUST_VIZ_WEB_BUILD}/dist CACHE INTERNAL "built gust_viz page")
if(GUST_BUILD_WEB AND GUST_NPM AND EXISTS ${GUST_VIZ_WEB_SRC}/package-lock.json)
  file(GLOB_RECURSE GUST_VIZ_WEB_SOURCES CONFIGURE_DEPENDS ${GUST_VIZ_WEB_SRC}/src/*)
  set(web_files ${GUST_VIZ_WEB_SRC}/index.html ${GUST_VIZ_WEB_SRC}/vite.config.js)
  file(MAKE_DIRECTORY ${GUST_VIZ_WEB_BUILD})
  add_custom_command(
    OUTPUT ${GUST_VIZ_WEB_BUILD}/node_modules/.gust_npm_ci
    COMMAND ${CMAKE_COMMAND} -E copy ${GUST_VIZ_WEB_SRC}/package.json ${GUST_VIZ_WEB_SRC}/package-lock.json
            ${GUST_VIZ_WEB_BUILD}/
    COMMAND ${GUST_NPM} ci --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${GUST_VIZ_WEB_BUILD}/node_modules/.gust_npm_ci
    WORKING_DIRECTORY ${GUST_VIZ_WEB_BUILD}
    DEPENDS ${GUST_VIZ_WEB_SRC}/package.json ${GUST_VIZ_WEB_SRC}/package-lock.json
    COMMENT "gust_viz web: npm ci"
    VERBATIM)
  add_custom_command(
    OUTPUT ${GUST_VIZ_WEB_DIST}/index.html
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${GUST_VIZ_WEB_BUILD}/src
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${GUST_VIZ_WEB_SRC}/src ${GUST_VIZ_WEB_BUILD}/src
    COMMAND ${CMAKE_COMMAND} -E copy ${web_files} ${GUST_VIZ_WEB_BUILD}/
    COMMAND ${GUST_NPM} run build --silent
    WORKING_DIRECTORY ${GUST_VIZ_WEB_BUILD}
    DEPENDS ${GUST_VIZ_WEB_BUILD}/node_modules/.gust_npm_ci ${web_files} ${GUST_VIZ_WEB_SOURCES}
    COMMENT "gust_viz web: vite build -> ${GUST_VIZ_WEB_DIST}"
    VERBATIM)
  add_custom_target(gust_viz_web ALL DEPENDS ${GUST_VIZ_WEB_DIST}/index.html)
elseif(NOT GUST_NPM)
  message(STATUS "gust_viz: npm not found, the web page is not built (gust_viz serves a notice instead)")
endif()

# What apps/gust_viz needs beyond the component (apps/CMakeLists.txt links it to
# gust_viz_component only): the closed loop for --lockstep-scenario, the sim's scenario
# loader for the wind zones, and where the built page is.
if(TARGET gust_viz_component)
  if(TARGET gust_closed_loop)
    target_link_libraries(gust_viz_component PUBLIC gust_closed_loop)
    target_compile_definitions(gust_viz_component PUBLIC GUST_VIZ_LOCKSTEP)
  endif()
  if(TARGET gust_sim_lib)
    target_link_libraries(gust_viz_component PUBLIC gust_sim_lib)
    target_compile_definitions(gust_viz_component PUBLIC GUST_VIZ_SCENARIO)
  endif()
  target_compile_definitions(gust_viz_component PUBLIC GUST_VIZ_DEFAULT_WEB_DIR="${GUST_VIZ_WEB_DIST}")
endif()
