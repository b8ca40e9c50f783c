# Runs a real jointd with --record (mock backend, lockstep) and has @mcap/core's reader check the
# recording against the run's report and telemetry (see check_jointd_recording.js).
get_filename_component(reader_dir ${CHECK} DIRECTORY)
if(NOT EXISTS ${reader_dir}/node_modules/@mcap/core)
  message(FATAL_ERROR "${reader_dir}/node_modules has no @mcap/core: run scripts/install-node-deps.sh")
endif()
file(REMOVE ${OUT}.mcap ${OUT}.json ${OUT}.csv)
execute_process(COMMAND ${JOINTD} --config ${CONFIG} --lockstep --duration 7 --log-level warn
                        --record ${OUT}.mcap --report ${OUT}.json --telemetry ${OUT}.csv
                RESULT_VARIABLE ran)
if(NOT ran EQUAL 0)
  message(FATAL_ERROR "jointd --record failed: ${ran}")
endif()
execute_process(COMMAND node ${CHECK} ${OUT}.mcap ${OUT}.json ${OUT}.csv RESULT_VARIABLE checked)
if(NOT checked EQUAL 0)
  message(FATAL_ERROR "@mcap/core's reader or the run's report disagree with ${OUT}.mcap")
endif()

# A recording that cannot be created ends the start with exit 1 and names the file.
execute_process(COMMAND ${JOINTD} --config ${CONFIG} --lockstep --duration 1
                        --record ${OUT}.missing/run.mcap
                RESULT_VARIABLE refused ERROR_VARIABLE refusal)
if(NOT refused EQUAL 1 OR NOT refusal MATCHES "cannot record: create .*run.mcap: No such file")
  message(FATAL_ERROR "--record into a missing folder: exit ${refused}, ${refusal}")
endif()
