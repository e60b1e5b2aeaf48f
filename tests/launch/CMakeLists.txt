# gust_launch_lib: the supervisor with small /bin/sh processes, launch files.
if(TARGET gust_launch_lib)
  add_executable(gust_launch_tests supervisor_test.cpp launch_config_test.cpp)
  target_link_libraries(gust_launch_tests PRIVATE gust_launch_lib gust_core yaml-cpp GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_launch_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(gust_launch_tests PROPERTIES TIMEOUT 60)
endif()

# The demo launch file as separate processes over DDS in real time (domains 80-81, 83): the
# flight, the flight with gust_frontend killed mid-way, the chaos flight. They never run at the same
# time (two real-time stacks on a small machine would starve each other).
set(GUST_FLIGHT_APPS gust_launch gust_sim gust_mapping gust_force_estimator gust_frontend gust_corridor gust_nmpc
  gust_topic)
set(GUST_HAVE_FLIGHT_APPS ON)
foreach(app IN LISTS GUST_FLIGHT_APPS)
  if(NOT TARGET ${app})
    set(GUST_HAVE_FLIGHT_APPS OFF)
  endif()
endforeach()
if(GUST_HAVE_FLIGHT_APPS)
  function(gust_add_flight_test target source timeout)
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE GTest::gtest_main gust_warnings)
    target_compile_definitions(${target} PRIVATE GUST_LAUNCH="$<TARGET_FILE:gust_launch>"
      GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(${target} ${GUST_FLIGHT_APPS})
    gtest_discover_tests(${target} PROPERTIES TIMEOUT ${timeout} RESOURCE_LOCK gust_realtime_flight)
  endfunction()
  gust_add_flight_test(gust_launch_flight_tests launch_flight_test.cpp 150)
  # The same flight while its components are SIGKILLed at seeded random times (domain 83):
  # up to a 120 s sim run, so a longer bound.
  gust_add_flight_test(gust_chaos_flight_tests chaos_flight_test.cpp 240)
endif()

# The gust_launch app on /bin/sh launch files.
if(TARGET gust_launch)
  add_executable(gust_launch_app_tests gust_launch_app_test.cpp)
  target_link_libraries(gust_launch_app_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_launch_app_tests PRIVATE GUST_LAUNCH="$<TARGET_FILE:gust_launch>"
    GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_launch_app_tests gust_launch)
  gtest_discover_tests(gust_launch_app_tests PROPERTIES TIMEOUT 60)
endif()
