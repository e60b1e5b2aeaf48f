# Corridor algorithm layer (no DDS, no bus, no PCL): convex obstacle-free polytopes around
# seed segments (FIRI-style inflation with an own MVIE solver) and the path covering.
add_library(gust_corridor_lib
  src/convex_polyhedron.cpp
  src/corridor_builder.cpp
  src/mvie.cpp
  src/point_grid.cpp
  src/polytope.cpp
  src/polytope_builder.cpp
  src/polytope_options.cpp
  src/synthetic_forest.cpp
)
target_include_directories(gust_corridor_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_corridor_lib PUBLIC Eigen3::Eigen gust_core PRIVATE gust_warnings)

# The component (bus + messages), only when the DDS types are built.
if(TARGET gust_msgs)
  add_library(gust_corridor_component src/corridor_component.cpp)
  target_include_directories(gust_corridor_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_corridor_component PUBLIC gust_corridor_lib gust_msgs gust_occupancy_view
    PRIVATE gust_warnings)
endif()
