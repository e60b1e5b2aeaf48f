# Front-end algorithm layer (no DDS): kinodynamic A* with the nominal force, its path type,
# the collision checkers (analytic, OccupancyView exact and pre-labelled), the replanning
# state machine and the frontend config.
add_library(gust_frontend_lib
  src/clearance.cpp
  src/collision_checker.cpp
  src/double_integrator.cpp
  src/frontend_config.cpp
  src/geofence.cpp
  src/kinodynamic_astar.cpp
  src/occupancy_checker.cpp
  src/replan_state_machine.cpp
  src/search_options.cpp
  src/search_result.cpp
)
target_include_directories(gust_frontend_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_frontend_lib PUBLIC Eigen3::Eigen gust_core gust_occupancy_view
  PRIVATE gust_warnings)

# The component (bus + messages), only when the DDS types are built.
if(TARGET gust_msgs)
  add_library(gust_frontend_component src/frontend_component.cpp)
  target_include_directories(gust_frontend_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_frontend_component PUBLIC gust_frontend_lib gust_msgs gust_occupancy_view
    PRIVATE gust_warnings)
endif()
