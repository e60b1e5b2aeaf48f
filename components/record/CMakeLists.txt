# Record and replay. gust_record_lib: the recording formats (SQLite bag and MCAP, CDR bytes;
# no DDS). gust_record_component: Recorder and Replayer on the Bus (needs the message types).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

# The IDL text of every project type, for MCAP Schema records: idl/*.idl embedded as
# string literals (regenerated when an .idl file changes).
file(GLOB record_idl_paths CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/*.idl)
set(record_idl_text "static const IdlFile kIdlFiles[] = {\n")
foreach(idl_path IN LISTS record_idl_paths)
  get_filename_component(name ${idl_path} NAME_WE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${idl_path})
  file(READ ${idl_path} idl_text)
  string(APPEND record_idl_text "    {\"${name}.idl\", R\"gustidl(${idl_text})gustidl\"},\n")
endforeach()
string(APPEND record_idl_text "};\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gust_idl_text.inc.new "${record_idl_text}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/gust_idl_text.inc.new ${CMAKE_CURRENT_BINARY_DIR}/gust_idl_text.inc COPYONLY)

add_library(gust_record_lib src/recording.cpp src/bag.cpp src/mcap.cpp src/idl_schemas.cpp)
target_include_directories(gust_record_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(gust_record_lib PUBLIC gust_core PRIVATE SQLite::SQLite3 PkgConfig::ZSTD PkgConfig::LZ4
  gust_warnings)

if(TARGET gust_msgs)
  add_library(gust_record_component src/bag_check.cpp src/recorder.cpp src/replayer.cpp)
  target_include_directories(gust_record_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(gust_record_component PUBLIC gust_record_lib gust_msgs PRIVATE gust_warnings)
endif()
