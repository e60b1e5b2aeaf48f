add_executable(gust_nmpc_tests
  model_test.cpp
  qp_test.cpp
  frs_test.cpp
  nmpc_test.cpp
)
target_compile_definitions(gust_nmpc_tests PRIVATE GUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gust_nmpc_tests PRIVATE gust_nmpc_lib GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_nmpc_tests)

# Reference test against IPOPT (Debian coinor-libipopt-dev), only when it is installed.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
if(IPOPT_FOUND)
  add_executable(gust_nmpc_ipopt_tests ipopt_test.cpp)
  target_link_libraries(gust_nmpc_ipopt_tests PRIVATE gust_nmpc_lib PkgConfig::IPOPT
    GTest::gtest_main gust_warnings)
  gtest_discover_tests(gust_nmpc_ipopt_tests)
else()
  message(STATUS "ipopt not found: gust_nmpc_ipopt_tests skipped")
endif()

# NmpcComponent in closed loop with the simulator on a LockstepBus.
if(TARGET gust_nmpc_component AND TARGET gust_sim_component)
  add_executable(gust_nmpc_component_tests component_test.cpp)
  target_link_libraries(gust_nmpc_component_tests PRIVATE gust_nmpc_component gust_sim_component
    GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_nmpc_component_tests PRIVATE GUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(gust_nmpc_component_tests)
endif()

# gust_nmpc as a process (DDS domain ids 70-74).
if(TARGET gust_nmpc AND TARGET gust_topic)
  add_executable(gust_nmpc_app_tests nmpc_app_test.cpp)
  target_link_libraries(gust_nmpc_app_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_nmpc_app_tests PRIVATE GUST_NMPC="$<TARGET_FILE:gust_nmpc>"
    GUST_TOPIC="$<TARGET_FILE:gust_topic>" GUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(gust_nmpc_app_tests gust_nmpc gust_topic)
  gtest_discover_tests(gust_nmpc_app_tests PROPERTIES TIMEOUT 90)
endif()

# Its own executable: it replaces the global operator new (heap filled with NaN bytes).
add_executable(gust_nmpc_qp_heap_tests qp_heap_test.cpp)
target_link_libraries(gust_nmpc_qp_heap_tests PRIVATE gust_nmpc_lib GTest::gtest_main gust_warnings)
gtest_discover_tests(gust_nmpc_qp_heap_tests)
