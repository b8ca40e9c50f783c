# The configuration reference of DOC (docs/configuration.md), between its markers, is what
# `jointd --describe-config` prints from the declarations. MODE=check fails, showing the difference,
# when the two differ; MODE=update rewrites the block.
#
#   cmake -DJOINTD=path/to/jointd -DDOC=docs/configuration.md -DMODE=check|update -P this file
set(begin_marker "<!-- config-reference:begin (generated: jointd --describe-config) -->")
set(end_marker "<!-- config-reference:end -->")

execute_process(COMMAND ${JOINTD} --describe-config
                OUTPUT_VARIABLE generated RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${JOINTD} --describe-config failed (${status})")
endif()
file(READ ${DOC} doc)
string(FIND "${doc}" "${begin_marker}" begin)
string(FIND "${doc}" "${end_marker}" end)
if(begin EQUAL -1 OR end LESS begin)
  message(FATAL_ERROR "${DOC}: no ${begin_marker} ... ${end_marker} block")
endif()
string(LENGTH "${end_marker}" end_length)
math(EXPR after "${end} + ${end_length}")
string(SUBSTRING "${doc}" 0 ${begin} head)
string(SUBSTRING "${doc}" ${after} -1 tail)
set(expected "${head}${begin_marker}\n\n${generated}\n${end_marker}${tail}")

if(MODE STREQUAL "update")
  if(NOT expected STREQUAL doc)
    file(WRITE ${DOC} "${expected}")
    message(STATUS "${DOC}: reference rewritten")
  endif()
elseif(NOT expected STREQUAL doc)
  get_filename_component(name ${DOC} NAME)
  set(generated_doc "${CMAKE_CURRENT_BINARY_DIR}/${name}.generated")
  file(WRITE ${generated_doc} "${expected}")
  find_program(DIFF diff)
  if(DIFF)
    execute_process(COMMAND ${DIFF} -u ${DOC} ${generated_doc})
  endif()
  message(FATAL_ERROR "${DOC} differs from what `jointd --describe-config` declares (above, "
                      "+ is declared); rewrite it: cmake --build build/release --target "
                      "config-reference")
endif()
