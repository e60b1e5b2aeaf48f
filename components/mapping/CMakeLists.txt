# Mapping algorithm layer (no DDS). Two libraries:
#  - gust_occupancy_view: consumer side (frontend, corridor). Eigen + gust_core only; it
#    decodes the OctoMap binary stream itself, so consumers never link PCL.
#  - gust_mapping_lib: the builder (PCL filtering + OctoMap insertion + window encoding).

add_library(gust_occupancy_view
  src/occupancy_view.cpp
  src/octree_binary.cpp
)
target_include_directories(gust_occupancy_view PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_occupancy_view PUBLIC gust_core Eigen3::Eigen PRIVATE gust_warnings)

add_library(gust_mapping_lib
  src/map_builder_config.cpp
  src/map_builder.cpp
  src/window_encoder.cpp
  src/synthetic_depth.cpp
  src/gust_octree.cpp
)
target_include_directories(gust_mapping_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# OctoMap and PCL only export variables (no imported targets here), so mark their include
# directories SYSTEM by hand to keep their warnings out of -Werror builds.
target_include_directories(gust_mapping_lib SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(gust_mapping_lib SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(gust_mapping_lib PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(gust_mapping_lib
  PUBLIC gust_occupancy_view gust_core Eigen3::Eigen ${OCTOMAP_LIBRARIES}
  PRIVATE ${PCL_LIBRARIES} gust_warnings)

# The component (bus + messages), only when the DDS types are built.
if(TARGET gust_msgs)
  add_library(gust_mapping_component src/mapping_component.cpp)
  target_include_directories(gust_mapping_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_mapping_component PUBLIC gust_mapping_lib gust_msgs PRIVATE gust_warnings)
endif()
