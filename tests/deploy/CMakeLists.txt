# Deployment: docker/compose.yaml and docker/.env against the repository and this build
# (docker-compose validates without an engine), the image's runtime package list, and the
# two-network-namespace flight (root). DDS domains: 88 (flight), 90 (healthchecks), see tests/README.md.
find_package(yaml-cpp REQUIRED)

# Every app target of this build, as name=path, for "the command names a built app".
set(GUST_DEPLOY_APP_TARGETS "")
set(GUST_DEPLOY_APP_DEPS "")
file(GLOB GUST_DEPLOY_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/gust_*.cpp)
foreach(src IN LISTS GUST_DEPLOY_APP_SOURCES)
  get_filename_component(app ${src} NAME_WE)
  if(TARGET ${app})
    list(APPEND GUST_DEPLOY_APP_TARGETS "${app}=$<TARGET_FILE:${app}>")
    list(APPEND GUST_DEPLOY_APP_DEPS ${app})
  endif()
endforeach()
string(REPLACE ";" "\\;" GUST_DEPLOY_APP_TARGETS_ESCAPED "${GUST_DEPLOY_APP_TARGETS}")

if(TARGET gust_topic)
  add_executable(gust_deploy_compose_tests compose_test.cpp)
  target_link_libraries(gust_deploy_compose_tests PRIVATE GTest::gtest_main yaml-cpp gust_warnings)
  target_compile_definitions(gust_deploy_compose_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    GUST_APPS_DIR="$<TARGET_FILE_DIR:gust_topic>" "GUST_APP_TARGETS=\"${GUST_DEPLOY_APP_TARGETS_ESCAPED}\"")
  add_dependencies(gust_deploy_compose_tests ${GUST_DEPLOY_APP_DEPS})
  gtest_discover_tests(gust_deploy_compose_tests PROPERTIES TIMEOUT 300)
endif()

# The flight needs the whole closed loop.
set(GUST_DEPLOY_FLIGHT_APPS gust_sim gust_mapping gust_force_estimator gust_frontend gust_corridor gust_nmpc gust_topic)
set(GUST_DEPLOY_HAVE_FLIGHT_APPS ON)
foreach(app IN LISTS GUST_DEPLOY_FLIGHT_APPS)
  if(NOT TARGET ${app})
    set(GUST_DEPLOY_HAVE_FLIGHT_APPS OFF)
  endif()
endforeach()
if(GUST_DEPLOY_HAVE_FLIGHT_APPS)
  add_executable(gust_deploy_flight_tests two_namespace_flight_test.cpp)
  target_link_libraries(gust_deploy_flight_tests PRIVATE GTest::gtest_main yaml-cpp gust_warnings)
  target_compile_definitions(gust_deploy_flight_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    GUST_APPS_DIR="$<TARGET_FILE_DIR:gust_sim>")
  add_dependencies(gust_deploy_flight_tests ${GUST_DEPLOY_FLIGHT_APPS})
  # One flight at a time: it is real time and the machine has 2 cores.
  gtest_discover_tests(gust_deploy_flight_tests PROPERTIES TIMEOUT 240 RUN_SERIAL ON)
endif()
