# Forest maps are built through the mapping pipeline with the tests' helper (forest_map.hpp).
add_executable(gust_bench_frontend bench_frontend.cpp)
target_include_directories(gust_bench_frontend PRIVATE ${PROJECT_SOURCE_DIR}/tests/frontend)
target_link_libraries(gust_bench_frontend PRIVATE gust_frontend_lib gust_mapping_lib gust_warnings)
