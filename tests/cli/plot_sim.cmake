# ctest plot_sim: `unidyn sim --plot` on a short run of the default scenario (the main job's command, shortened),
# with the Python that has matplotlib; fails unless a PNG is written. Also: without a usable Python the run still
# writes its CSV and fails with an error naming the plot.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(ENV{UNIDYN_PLOT_PYTHON} "${PYTHON}")
execute_process(COMMAND "${CLI}" sim --duration 0.5 --csv "${WORK}/sim.csv" --plot "${WORK}/sim.png" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "plot +${WORK}/sim.png")
  message(FATAL_ERROR "unidyn sim --plot failed (${rc}): ${out}${err}")
endif()
file(SIZE "${WORK}/sim.png" size)
file(READ "${WORK}/sim.png" magic LIMIT 8 HEX)
if(NOT magic STREQUAL "89504e470d0a1a0a" OR size LESS 10000)
  message(FATAL_ERROR "unidyn sim --plot wrote no PNG (${size} bytes, header ${magic})")
endif()
set(ENV{UNIDYN_PLOT_PYTHON} "${WORK}/no-such-python")
execute_process(COMMAND "${CLI}" sim --duration 0.1 --csv "${WORK}/again.csv" --plot "${WORK}/again.png" --quiet
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "the plot was not drawn" OR NOT EXISTS "${WORK}/again.csv")
  message(FATAL_ERROR "unidyn sim --plot without a Python: status ${rc}, stderr: ${err}")
endif()
message(STATUS "unidyn sim --plot wrote ${WORK}/sim.png (${size} bytes)")
