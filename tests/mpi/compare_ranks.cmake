# Runs one fluid case on one rank (no mpirun: the plain program) and under mpirun with each of
# CONFIGS ("NP" for the automatic grid, "NP:AxBxC" for a given one), and requires the final
# populations to be bitwise those of the one-rank run: the summaries' populations_digest
# (src/parallel/digest.cpp) must be equal, and so must the thermal lattice's (thermal.
# populations_digest) where the case has one. Outflows, a sum over the face's ranks in rank order,
# may differ at round-off (summation order): those whose printed values differ are listed.
#   cmake -DBRIDGELB=... -DMPIEXEC=... -DCASE=... -DNAME=... -DWORKDIR=... -DCONFIGS="2;4;2:2x1x1"
#         [-DSETS="key=value;..."] -P compare_ranks.cmake
include(${CMAKE_CURRENT_LIST_DIR}/ranks_common.cmake)

function(run_one label)  # ARGN: the command before "run"
  run_case(${label} ${ARGN})
  file(READ ${WORKDIR}/${label}/${NAME}_summary.json js)
  set(js "${js}" PARENT_SCOPE)
endfunction()

set(EXTRA)
run_one(ranks1)
string(JSON ref GET "${js}" populations_digest)
string(JSON ref_thermal ERROR_VARIABLE no_thermal GET "${js}" thermal populations_digest)
string(JSON nfaces ERROR_VARIABLE no_outflow LENGTH "${js}" outflow_m3_s)
set(ref_js "${js}")
message(STATUS "${NAME}: 1 rank, digest ${ref}")
set(failed "")
foreach(cfg ${CONFIGS})
  parse_config(${cfg})
  run_one(${label} ${MPIEXEC} --allow-run-as-root --oversubscribe -np ${np})
  string(JSON got GET "${js}" populations_digest)
  string(JSON rgrid ERROR_VARIABLE no_grid GET "${js}" ranks_grid)
  set(worst 0)
  if(NOT no_outflow)
    math(EXPR last "${nfaces} - 1")
    foreach(i RANGE ${last})
      string(JSON face MEMBER "${ref_js}" outflow_m3_s ${i})
      string(JSON a GET "${ref_js}" outflow_m3_s ${face})
      string(JSON b GET "${js}" outflow_m3_s ${face})
      if(NOT a STREQUAL b)
        set(worst "${worst} ${face}: ${a} vs ${b};")
      endif()
    endforeach()
  endif()
  message(STATUS "${NAME}: ${label} (grid ${rgrid}), digest ${got}; outflows that differ in print: ${worst}")
  if(NOT got STREQUAL ref)
    string(APPEND failed " ${label} (${got})")
  endif()
  if(NOT no_thermal)
    string(JSON got_thermal GET "${js}" thermal populations_digest)
    message(STATUS "${NAME}: ${label} thermal digest ${got_thermal} (1 rank ${ref_thermal})")
    if(NOT got_thermal STREQUAL ref_thermal)
      string(APPEND failed " ${label} (thermal ${got_thermal})")
    endif()
  endif()
endforeach()
if(failed)
  message(FATAL_ERROR "${NAME}: populations differ from the one-rank run (${ref}) at:${failed}")
endif()
