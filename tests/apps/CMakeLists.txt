# Apps: every gust_* answers --help and --version; gust_topic across processes
# (domain ids 20-29).
set(GUST_APPS gust_topic gust_sim gust_mapping gust_record gust_replay gust_bag gust_bench gust_force_estimator gust_frontend gust_corridor gust_nmpc gust_launch gust_viz gust_ros2_bridge gust_px4)
foreach(app IN LISTS GUST_APPS)
  if(TARGET ${app})
    add_test(NAME ${app}.help COMMAND ${app} --help)
    set_tests_properties(${app}.help PROPERTIES PASS_REGULAR_EXPRESSION "Usage:")
    add_test(NAME ${app}.version COMMAND ${app} --version)
    set_tests_properties(${app}.version PROPERTIES PASS_REGULAR_EXPRESSION "${app} [0-9]+\\.[0-9]+\\.[0-9]+")
  endif()
endforeach()

# Command-line errors of every built app exit 2 naming the problem (no DDS involved).
set(GUST_BUILT_APPS "")
foreach(app IN LISTS GUST_APPS)
  if(TARGET ${app})
    list(APPEND GUST_BUILT_APPS ${app})
  endif()
endforeach()
if(GUST_BUILT_APPS)
  add_executable(gust_cli_errors_tests cli_errors_test.cpp)
  target_link_libraries(gust_cli_errors_tests PRIVATE GTest::gtest_main gust_warnings)
  string(REPLACE ";" "," GUST_BUILT_APPS_DEFINE "${GUST_BUILT_APPS}")
  target_compile_definitions(gust_cli_errors_tests PRIVATE GUST_APPS_DIR="${CMAKE_BINARY_DIR}/apps"
    GUST_BUILT_APPS="${GUST_BUILT_APPS_DEFINE}" GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_cli_errors_tests ${GUST_BUILT_APPS})
  gtest_discover_tests(gust_cli_errors_tests PROPERTIES TIMEOUT 120)
endif()

if(TARGET gust_topic)
  add_executable(gust_topic_tests gust_topic_test.cpp)
  target_link_libraries(gust_topic_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_topic_tests PRIVATE GUST_TOPIC="$<TARGET_FILE:gust_topic>"
    GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_topic_tests gust_topic)
  gtest_discover_tests(gust_topic_tests PROPERTIES TIMEOUT 90)
endif()


if(TARGET gust_sim AND TARGET gust_mapping)
  add_executable(gust_sim_mapping_tests gust_sim_mapping_test.cpp)
  target_link_libraries(gust_sim_mapping_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_sim_mapping_tests PRIVATE GUST_SIM="$<TARGET_FILE:gust_sim>"
    GUST_MAPPING="$<TARGET_FILE:gust_mapping>" GUST_TOPIC="$<TARGET_FILE:gust_topic>"
    GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_sim_mapping_tests gust_sim gust_mapping gust_topic)
  gtest_discover_tests(gust_sim_mapping_tests PROPERTIES TIMEOUT 90)
endif()

if(TARGET gust_record AND TARGET gust_sim AND TARGET gust_topic)
  add_executable(gust_record_app_tests gust_record_test.cpp)
  target_link_libraries(gust_record_app_tests PRIVATE GTest::gtest_main gust_warnings)
  target_compile_definitions(gust_record_app_tests PRIVATE GUST_SIM="$<TARGET_FILE:gust_sim>"
    GUST_RECORD="$<TARGET_FILE:gust_record>" GUST_BAG="$<TARGET_FILE:gust_bag>"
    GUST_REPLAY="$<TARGET_FILE:gust_replay>" GUST_TOPIC="$<TARGET_FILE:gust_topic>"
    GUST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gust_record_app_tests gust_sim gust_record gust_bag gust_replay gust_topic)
  gtest_discover_tests(gust_record_app_tests PROPERTIES TIMEOUT 120)
endif()
