# DDS-Security on real processes (docs/security.md): keystores written by scripts/security
# into the test folder. DDS domains 100-109 (tests/README.md): 101 the secure demo flight,
# 102-104 security_test.cpp; 105 the two-host capture (tests/deploy).
set(GUST_SECURITY_APPS gust_topic gust_nmpc gust_corridor gust_mapping)
gust_have_targets(GUST_HAVE_SECURITY_APPS ${GUST_SECURITY_APPS})
if(GUST_HAVE_SECURITY_APPS)
  add_executable(gust_security_tests security_test.cpp)
  target_link_libraries(gust_security_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_security_tests PRIVATE GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    GUST_APPS_DIR="$<TARGET_FILE_DIR:gust_topic>")
  add_dependencies(gust_security_tests ${GUST_SECURITY_APPS})
  gtest_discover_tests(gust_security_tests PROPERTIES TIMEOUT 120)
endif()

# The demo flight with security (real time: one flight at a time, the lock of tests/launch).
set(GUST_SECURE_FLIGHT_APPS gust_launch gust_sim gust_mapping gust_force_estimator gust_frontend gust_corridor gust_nmpc
  gust_topic)
gust_have_targets(GUST_HAVE_SECURE_FLIGHT_APPS ${GUST_SECURE_FLIGHT_APPS})
if(GUST_HAVE_SECURE_FLIGHT_APPS)
  add_executable(gust_secure_flight_tests secure_flight_test.cpp)
  target_link_libraries(gust_secure_flight_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_secure_flight_tests PRIVATE GUST_LAUNCH="$<TARGET_FILE:gust_launch>"
    GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_secure_flight_tests ${GUST_SECURE_FLIGHT_APPS})
  gtest_discover_tests(gust_secure_flight_tests PROPERTIES TIMEOUT 180 RESOURCE_LOCK gust_realtime_flight)
endif()
