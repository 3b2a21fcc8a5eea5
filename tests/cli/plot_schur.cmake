# ctest plot_schur: `unidyn bench --schur --json` on two small models, then scripts/plot-schur.py on its output;
# fails unless the script writes a PNG. Also: the script's error on a JSON without Schur rows.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${CLI}" bench space1 space2 --schur --min-time 0.01 --repetitions 1 --states 3 --json
                OUTPUT_FILE "${WORK}/schur.json" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "unidyn bench --schur failed (${rc}): ${err}")
endif()
execute_process(COMMAND "${PYTHON}" "${SCRIPT}" "${WORK}/schur.json" "${WORK}/schur.png" RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "plot-schur.py failed (${rc}): ${out}${err}")
endif()
file(SIZE "${WORK}/schur.png" size)
file(READ "${WORK}/schur.png" magic LIMIT 8 HEX)
if(NOT magic STREQUAL "89504e470d0a1a0a" OR size LESS 10000)
  message(FATAL_ERROR "plot-schur.py wrote no PNG (${size} bytes, header ${magic})")
endif()
# a benchmark JSON without the Schur rows: a clear error, status 1
file(WRITE "${WORK}/other.json" "{\"results\": [{\"algorithm\": \"ABA\", \"active_dofs\": 7, \"unidyn_ns\": 1, \"pinocchio_ns\": null}]}")
execute_process(COMMAND "${PYTHON}" "${SCRIPT}" "${WORK}/other.json" "${WORK}/other.png" RESULT_VARIABLE rc
                ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "no SCHUR rows")
  message(FATAL_ERROR "plot-schur.py on a JSON without SCHUR rows: status ${rc}, stderr: ${err}")
endif()
message(STATUS "plot-schur.py wrote ${WORK}/schur.png (${size} bytes)")
