# jointd-tune (tools/tune/): its unittest suite against a stand-in jointd, with Debian's Python,
# where python3-optuna, -yaml, -matplotlib, -sklearn and -psycopg2 are installed; its PostgreSQL
# tests start a throwaway cluster of their own (Debian's postgresql). Killed workers wait out
# their grace periods: minutes on a loaded machine.
add_test(NAME tune_unittest
  COMMAND /usr/bin/python3 -m unittest discover -s tests -t . -v
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tools/tune)
set_tests_properties(tune_unittest PROPERTIES TIMEOUT 900)
