# Simulator algorithm layer: world, forces, vehicle, autopilot, sensors, scenario files.
# Pure C++/Eigen (no DDS, no bus); SimComponent / gust_sim wrap it.
add_library(gust_sim_lib
  src/autopilot.cpp
  src/force_field.cpp
  src/quadrotor.cpp
  src/scenario.cpp
  src/sensors.cpp
  src/setpoint_guard.cpp
  src/simulator.cpp
  src/world.cpp
)
target_include_directories(gust_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_sim_lib PUBLIC gust_core Eigen3::Eigen PRIVATE gust_warnings)

# The component (bus + messages), only when the DDS types are built.
if(TARGET gust_msgs)
  add_library(gust_sim_component src/sim_component.cpp)
  target_include_directories(gust_sim_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_sim_component PUBLIC gust_sim_lib gust_msgs PRIVATE gust_warnings)
endif()
