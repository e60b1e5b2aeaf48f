# NMPC algorithm layer (no DDS): quadrotor model with RK4 sensitivities, the structured
# interior-point QP solver, the forward-reachable-set safe ellipsoids and the SQP-RTI
# solver. Eigen + gust_core only.
add_library(gust_nmpc_lib
  src/frs.cpp
  src/model.cpp
  src/nmpc_component_config.cpp
  src/nmpc_config.cpp
  src/nmpc_solver.cpp
)
target_include_directories(gust_nmpc_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_nmpc_lib PUBLIC gust_core Eigen3::Eigen PRIVATE gust_warnings)

# The gust_nmpc component (on gust::Bus; needs the message library).
if(TARGET gust_msgs)
  add_library(gust_nmpc_component src/nmpc_component.cpp)
  target_include_directories(gust_nmpc_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_nmpc_component PUBLIC gust_nmpc_lib gust_msgs PRIVATE gust_warnings)
endif()
