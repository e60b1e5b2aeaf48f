# One main() per process: parse the CLI, load config, build the component on a DdsBus,
# spin. Every app answers --help and --version.
function(gust_app name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gust_dds gust_msgs gust_warnings)
  install(TARGETS ${name} RUNTIME DESTINATION bin)
endfunction()

gust_app(gust_topic gust_topic.cpp)

if(TARGET gust_sim_component)
  gust_app(gust_sim gust_sim.cpp)
  target_link_libraries(gust_sim PRIVATE gust_sim_component)
endif()
if(TARGET gust_mapping_component)
  gust_app(gust_mapping gust_mapping.cpp)
  target_link_libraries(gust_mapping PRIVATE gust_mapping_component)
endif()
