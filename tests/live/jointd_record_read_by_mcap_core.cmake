# Runs a real jointd with --record (lockstep) for DURATION seconds (7 unless given) and has
# @mcap/core's reader, the script CHECK, check the recording against the run's report and
# telemetry: `node CHECK RUN.mcap REPORT.json TELEMETRY.csv CHECK_ARGS...`. With REFUSAL, also
# that a recording which cannot be created ends the start.
get_filename_component(reader_dir ${CHECK} DIRECTORY)
if(NOT EXISTS ${reader_dir}/node_modules/@mcap/core)
  message(FATAL_ERROR "${reader_dir}/node_modules has no @mcap/core: run scripts/install-node-deps.sh")
endif()
if(NOT DEFINED DURATION)
  set(DURATION 7)
endif()
string(REPLACE "," ";" check_args "${CHECK_ARGS}")
file(REMOVE ${OUT}.mcap ${OUT}.json ${OUT}.csv)
# At the info level, so the recording has the cycles' and the supervisor's log lines.
execute_process(COMMAND ${JOINTD} --config ${CONFIG} --lockstep --duration ${DURATION}
                        --log-level info --record ${OUT}.mcap --report ${OUT}.json
                        --telemetry ${OUT}.csv
                OUTPUT_FILE ${OUT}.out ERROR_FILE ${OUT}.log RESULT_VARIABLE ran)
if(NOT ran EQUAL 0)
  message(FATAL_ERROR "jointd --record failed: ${ran}; its log is ${OUT}.log")
endif()
execute_process(COMMAND node ${CHECK} ${OUT}.mcap ${OUT}.json ${OUT}.csv ${check_args}
                RESULT_VARIABLE checked)
if(NOT checked EQUAL 0)
  message(FATAL_ERROR "@mcap/core's reader or the run's report disagree with ${OUT}.mcap")
endif()
if(NOT REFUSAL)
  return()
endif()

# A recording that cannot be created ends the start with exit 1 and names the file.
execute_process(COMMAND ${JOINTD} --config ${CONFIG} --lockstep --duration 1
                        --record ${OUT}.missing/run.mcap
                RESULT_VARIABLE refused ERROR_VARIABLE refusal)
if(NOT refused EQUAL 1 OR NOT refusal MATCHES "--record: cannot write .*run.mcap: No such file or directory \\(ENOENT\\); nothing moved")
  message(FATAL_ERROR "--record into a missing folder: exit ${refused}, ${refusal}")
endif()
