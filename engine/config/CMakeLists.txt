# tfsi_config: YAML run configs (schema, validation, resolved config, generated docs/config.md)
add_library(tfsi_config STATIC
  src/schema.cpp
  src/run_config.cpp
  src/reference.cpp
  src/shape.cpp)
add_library(tfsi::config ALIAS tfsi_config)
target_include_directories(tfsi_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tfsi_config PUBLIC tfsi_geometry PRIVATE yaml-cpp tfsi_warnings)

add_executable(tfsi-config-doc src/config_doc_main.cpp)
target_link_libraries(tfsi-config-doc PRIVATE tfsi_config tfsi_warnings)
