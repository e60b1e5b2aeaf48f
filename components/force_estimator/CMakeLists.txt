# Force estimator algorithm layer (no DDS): sliding-window inertial-dynamics-pose
# estimation of the external force with Ceres.
add_library(gust_force_estimator_lib
  src/estimator_config.cpp
  src/factors.cpp
  src/force_statistics.cpp
  src/preintegration.cpp
  src/sliding_window_estimator.cpp
)
target_include_directories(gust_force_estimator_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_force_estimator_lib PUBLIC gust_core Eigen3::Eigen Ceres::ceres
  PRIVATE gust_warnings)

# Runs the estimator on the simulator: shared by the tests and the bench.
if(TARGET gust_sim_lib)
  add_library(gust_force_estimator_sim src/sim_run.cpp)
  target_link_libraries(gust_force_estimator_sim PUBLIC gust_force_estimator_lib gust_sim_lib
    PRIVATE gust_warnings)
endif()

# The component (DDS message types, Bus): the gust_force_estimator process's core.
if(TARGET gust_msgs)
  add_library(gust_force_estimator_component src/force_estimator_component.cpp)
  target_include_directories(gust_force_estimator_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_force_estimator_component PUBLIC gust_force_estimator_lib gust_msgs
    PRIVATE gust_warnings)
endif()
