# jointd-tune (tools/tune/): its unittest suite against a stand-in jointd, with Debian's Python,
# where python3-optuna, -yaml, -matplotlib and -sklearn are installed.
add_test(NAME tune_unittest
  COMMAND /usr/bin/python3 -m unittest discover -s tests -t . -v
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tools/tune)
set_tests_properties(tune_unittest PROPERTIES TIMEOUT 600)
