# ctest plot_dynamics: `unidyn bench --json` (ABA, RNEA, CRBA) on two small models, then scripts/plot-dynamics.py
# on its output; fails unless the script writes a PNG. Also: the script's error on a JSON without those rows.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${CLI}" bench space1 space2 --min-time 0.01 --repetitions 1 --states 3 --json
                OUTPUT_FILE "${WORK}/dynamics.json" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "unidyn bench failed (${rc}): ${err}")
endif()
execute_process(COMMAND "${PYTHON}" "${SCRIPT}" "${WORK}/dynamics.json" "${WORK}/dynamics.png" RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "plot-dynamics.py failed (${rc}): ${out}${err}")
endif()
file(SIZE "${WORK}/dynamics.png" size)
file(READ "${WORK}/dynamics.png" magic LIMIT 8 HEX)
if(NOT magic STREQUAL "89504e470d0a1a0a" OR size LESS 10000)
  message(FATAL_ERROR "plot-dynamics.py wrote no PNG (${size} bytes, header ${magic})")
endif()
# a benchmark JSON with only Schur rows: a clear error, status 1
file(WRITE "${WORK}/other.json" "{\"results\": [{\"algorithm\": \"SCHUR\", \"nv\": 13, \"model\": \"m\", \"unidyn_ns\": 1}]}")
execute_process(COMMAND "${PYTHON}" "${SCRIPT}" "${WORK}/other.json" "${WORK}/other.png" RESULT_VARIABLE rc
                ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "no ABA, RNEA or CRBA rows")
  message(FATAL_ERROR "plot-dynamics.py on a JSON without ABA/RNEA/CRBA rows: status ${rc}, stderr: ${err}")
endif()
message(STATUS "plot-dynamics.py wrote ${WORK}/dynamics.png (${size} bytes)")
