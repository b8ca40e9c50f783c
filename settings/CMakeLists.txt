# The declaration of settings and counters (fields.hpp, header-only, no dependencies: the real-time
# rooms declare their structs with it) ...
add_library(jointd_settings_fields INTERFACE)
target_include_directories(jointd_settings_fields INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# ... and YAML configuration read with file:line:column errors: a document of included files and a
# validating reader over its sections. Neutral: the HAL, the simulation and the daemon use it.
add_library(jointd_settings STATIC config_source.cpp config_reader.cpp document.cpp
                                   yaml_file.cpp)
target_include_directories(jointd_settings PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jointd_settings PUBLIC jointd_settings_fields yaml-cpp PRIVATE fmt::fmt)
