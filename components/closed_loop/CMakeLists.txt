# The whole stack in one process on a LockstepBus (gust_bench, closed-loop tests).
if(TARGET gust_sim_component AND TARGET gust_force_estimator_component AND TARGET gust_mapping_component
   AND TARGET gust_frontend_component AND TARGET gust_corridor_component AND TARGET gust_nmpc_component)
  add_library(gust_closed_loop src/trial.cpp src/fault_plan.cpp src/component_bus.cpp)
  target_include_directories(gust_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_closed_loop PUBLIC Threads::Threads gust_sim_component gust_force_estimator_component
    gust_mapping_component gust_frontend_component gust_corridor_component gust_nmpc_component
    PRIVATE gust_warnings)
endif()
