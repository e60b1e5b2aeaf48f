add_library(gust_core
  src/config.cpp
)
target_include_directories(gust_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp gust_warnings)
