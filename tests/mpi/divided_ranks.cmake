# Runs a coupled case on one rank (the plain program) and under mpirun with each of CONFIGS
# ("NP" automatic grid, "NP:AxBxC" a given one) with `--grains divided`, and requires
#  - the grains CSV to hold the same (id, time) rows as the one-rank run's, and every grain's
#    position within MAX_DX (m) of the one-rank run's up to UNTIL (s)
#    (tools/compare_grains_csv.py; the DEM's force sums are added in another order on ranks,
#    so not bitwise);
#  - the summary's SUMMARY_KEYS (default: the grain counts present, lost, in_wellbore,
#    in_fracture, in_box, and bridge for bridge.formed) to be the one-rank run's.
#   cmake -DBRIDGELB=... -DMPIEXEC=... -DCASE=... -DNAME=... -DWORKDIR=... -DCONFIGS=2,4
#         -DMAX_DX=1e-12 -DUNTIL=0.12 -DTOOLS=... [-DSETS=key=value,...] -P divided_ranks.cmake
# (lists separated by commas: a ";" does not survive add_test's quoting)
string(REPLACE "," ";" CONFIGS "${CONFIGS}")
include(${CMAKE_CURRENT_LIST_DIR}/divided_common.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/ranks_common.cmake)

set(EXTRA)
run_case(ranks1)
summary_figures(ranks1 ref)
set(failed "")
foreach(cfg ${CONFIGS})
  parse_config(${cfg})
  list(APPEND EXTRA --grains divided)
  run_case(${label} ${MPIEXEC} --allow-run-as-root --oversubscribe -np ${np})
  file(READ ${WORKDIR}/${label}/${NAME}_summary.json j)
  string(JSON mode ERROR_VARIABLE e GET "${j}" grains_on_ranks)
  if(NOT mode STREQUAL "divided")
    list(APPEND failed "${label}: the summary says grains_on_ranks = ${mode}")
  endif()
  summary_figures(${label} figs)
  if(NOT figs STREQUAL ref)
    list(APPEND failed "${label}: summary ${figs}, one rank ${ref}")
  endif()
  execute_process(COMMAND /usr/bin/python3 ${TOOLS}/compare_grains_csv.py ${WORKDIR}/ranks1/${NAME}_grains.csv
                          ${WORKDIR}/${label}/${NAME}_grains.csv --max-dx ${MAX_DX} --until ${UNTIL} ${dT_args}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${NAME} ${label} (--grains divided) against one rank:\n${out}${err}")
  if(NOT rc EQUAL 0)
    list(APPEND failed "${label}: positions beyond ${MAX_DX} m${dT_what} before t = ${UNTIL} s (or the rows differ)")
  endif()
endforeach()
if(failed)
  string(REPLACE ";" "\n" failed "${failed}")
  message(FATAL_ERROR "${NAME}:\n${failed}")
endif()
