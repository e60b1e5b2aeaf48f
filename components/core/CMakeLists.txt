# gust_core: config, math, time, logging, the Bus interface and the LockstepBus:
# no DDS, so algorithm libraries and lockstep tests build without it.
add_library(gust_core
  src/bus.cpp
  src/config.cpp
  src/lockstep_bus.cpp
  src/log.cpp
  src/wire_naming.cpp
)
target_include_directories(gust_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gust_core PUBLIC Eigen3::Eigen spdlog::spdlog PRIVATE yaml-cpp gust_warnings)

if(GUST_WITH_DDS)
  # gust_dds: the DdsBus on Fast DDS, and the shared app scaffolding (CLI, signals).
  # OpenSSL (libssl-dev, which libfastrtps-dev depends on): the DDS-Security keystore
  # checks before Fast DDS loads it (dds_security.cpp).
  find_package(OpenSSL REQUIRED)
  add_library(gust_dds src/dds_bus.cpp src/dds_security.cpp src/app.cpp)
  target_link_libraries(gust_dds PUBLIC gust_core fastrtps fastcdr CLI11::CLI11 Threads::Threads
    PRIVATE OpenSSL::Crypto gust_warnings)
  target_compile_definitions(gust_dds PRIVATE GUST_VERSION_STRING="${GUST_VERSION_STRING}")
endif()
