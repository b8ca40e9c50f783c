# Tiny plugins that are each wrong in one way, built away from the real plugin folder so neither
# the daemon nor an install ever picks them up.
set(test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/test_plugins)
set(test_plugins no_entry unresolved_symbol wrong_abi broken_descriptor)
foreach(plugin IN LISTS test_plugins)
  add_library(jointd_test_plugin_${plugin} MODULE test_plugins/${plugin}.cpp)
  target_link_libraries(jointd_test_plugin_${plugin} PRIVATE jointd_controller_abi)
  set_target_properties(jointd_test_plugin_${plugin} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${plugin}
    CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${test_plugin_dir})
  list(APPEND test_plugin_targets jointd_test_plugin_${plugin})
endforeach()

set(loader_test_sources plugin_loader_test.cpp params_test.cpp param_policy_test.cpp describe_test.cpp)
set(loader_test_libs jointd_loader GTest::gmock nlohmann_json::nlohmann_json)
# The counting allocator exists only without sanitizers (they own operator new).
if(TARGET jointd_allocation_counter)
  list(APPEND loader_test_sources plugin_allocation_test.cpp)
  list(APPEND loader_test_libs jointd_allocation_counter)
endif()
jointd_add_test(jointd_loader_test SOURCES ${loader_test_sources} LIBS ${loader_test_libs})
target_compile_definitions(jointd_loader_test PRIVATE JOINTD_TEST_PLUGIN_DIR="${test_plugin_dir}")
target_include_directories(jointd_loader_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(jointd_loader_test jointd_pi ${test_plugin_targets})
# The FAM plugin is tested the same way as soon as its target exists.
if(TARGET jointd_fam)
  target_compile_definitions(jointd_loader_test PRIVATE JOINTD_TEST_FAM_PLUGIN)
  add_dependencies(jointd_loader_test jointd_fam)
endif()

# Parameter declarations that disagree with their lookups must not build (jointd/param_decls.hpp):
# the file compiles as it is and fails with each planted mistake, the compiler naming it.
set(param_decls_compile ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only
  -I${PROJECT_SOURCE_DIR}/plugins/abi/include
  ${CMAKE_CURRENT_SOURCE_DIR}/test_plugins/param_decls_mismatch.cpp)
add_test(NAME param_decls_compile COMMAND ${param_decls_compile})
foreach(plant IN ITEMS
    "misspelt_name:parameter_not_declared"
    "duplicate_name:parameter_declared_twice"
    "default_outside_range:default_outside_its_range"
    "enum_range:enum_range_is_not_its_choices"
    "misspelt_choice:choice_not_declared"
    "choice_order:static.assert(ion)? failed")
  string(REPLACE ":" ";" plant "${plant}")
  list(GET plant 0 mistake)
  list(GET plant 1 diagnostic)
  string(TOUPPER "${mistake}" macro)
  add_test(NAME param_decls_refuse_${mistake} COMMAND ${param_decls_compile} -DPLANT_${macro})
  set_tests_properties(param_decls_refuse_${mistake} PROPERTIES
    PASS_REGULAR_EXPRESSION "${diagnostic}")
endforeach()
