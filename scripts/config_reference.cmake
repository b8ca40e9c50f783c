# A generated block of a doc, between its markers, is what its generator prints: by default the
# configuration reference of DOC (docs/configuration.md), from `jointd --describe-config`; with
# BLOCK, GENERATOR (GENERATOR_ARGS: its arguments, space-separated) and SHOWN another block
# (docs/control-socket.md's method-reference, docs/configuration.md's plugin-reference). MODE=check
# fails, showing the difference, when the two differ; MODE=update rewrites the block (the build
# target named BLOCK does).
#
#   cmake -DJOINTD=path/to/jointd -DDOC=docs/configuration.md -DMODE=check|update -P this file
#   cmake -DBLOCK=NAME -DGENERATOR=path [-DGENERATOR_ARGS="..."] -DSHOWN="what it is" -DDOC=...
#         -DMODE=... -P this file
if(NOT DEFINED BLOCK)
  set(BLOCK config-reference)
  set(GENERATOR ${JOINTD} --describe-config)
  set(SHOWN "jointd --describe-config")
endif()
set(begin_marker "<!-- ${BLOCK}:begin (generated: ${SHOWN}) -->")
set(end_marker "<!-- ${BLOCK}:end -->")

separate_arguments(generator_args UNIX_COMMAND "${GENERATOR_ARGS}")
execute_process(COMMAND ${GENERATOR} ${generator_args} OUTPUT_VARIABLE generated
                RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${SHOWN} failed (${status})")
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
    message(STATUS "${DOC}: ${BLOCK} rewritten")
  endif()
elseif(NOT expected STREQUAL doc)
  get_filename_component(name ${DOC} NAME)
  set(generated_doc "${CMAKE_CURRENT_BINARY_DIR}/${name}.generated")
  file(WRITE ${generated_doc} "${expected}")
  find_program(DIFF diff)
  if(DIFF)
    execute_process(COMMAND ${DIFF} -u ${DOC} ${generated_doc})
  endif()
  message(FATAL_ERROR "${DOC} differs from what `${SHOWN}` prints (above, + is generated); "
                      "rewrite it: cmake --build build/release --target ${BLOCK}")
endif()
