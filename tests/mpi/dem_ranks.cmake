# Runs a dry DEM case on one rank (the plain program) and under mpirun with each of CONFIGS
# ("NP" automatic grid, "NP:AxBxC" a given one), and requires
#  - the grain count of every row of the energy series to be the one-rank run's (bitwise);
#  - every grain's position within MAX_DX (m) of the one-rank run's in each frame up to UNTIL (s)
#    (tools/compare_dem_frames.py; the force sums' order differs across ranks, so not bitwise);
#  - a second run on the first CONFIGS entry to write bitwise the same frames and series.
#   cmake -DBRIDGELB=... -DMPIEXEC=... -DCASE=... -DNAME=... -DWORKDIR=... -DCONFIGS=2,4,4:2x2x1
#         -DMAX_DX=1e-10 -DUNTIL=6e-4 -DTOOLS=... [-DSETS=key=value,...] -P dem_ranks.cmake
# (lists separated by commas: a ";" does not survive add_test's quoting)
string(REPLACE "," ";" CONFIGS "${CONFIGS}")
string(REPLACE "," ";" SETS "${SETS}")
include(${CMAKE_CURRENT_LIST_DIR}/ranks_common.cmake)

# The particles column (5th) of the energy series, one entry per row.
function(grain_counts label out)
  file(STRINGS ${WORKDIR}/${label}/${NAME}-dem.csv rows)
  list(REMOVE_AT rows 0)
  set(counts)
  foreach(r ${rows})
    string(REPLACE "," ";" f "${r}")
    list(GET f 4 n)
    list(APPEND counts ${n})
  endforeach()
  set(${out} "${counts}" PARENT_SCOPE)
endfunction()

set(EXTRA)
run_case(ranks1)
grain_counts(ranks1 ref_counts)
set(failed "")
set(first "")
foreach(cfg ${CONFIGS})
  parse_config(${cfg})
  if(first STREQUAL "")
    set(first ${label})
    set(first_np ${np})
    set(first_extra ${EXTRA})
  endif()
  run_case(${label} ${MPIEXEC} --allow-run-as-root --oversubscribe -np ${np})
  grain_counts(${label} counts)
  if(NOT counts STREQUAL ref_counts)
    list(APPEND failed "${label}: grain counts ${counts}, one rank ${ref_counts}")
  endif()
  execute_process(COMMAND /usr/bin/python3 ${TOOLS}/compare_dem_frames.py ${WORKDIR}/ranks1/${NAME}.pvd
                          ${WORKDIR}/${label}/${NAME}.pvd --max-dx ${MAX_DX} --until ${UNTIL}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${NAME} ${label} against one rank:\n${out}${err}")
  if(NOT rc EQUAL 0)
    list(APPEND failed "${label}: positions beyond ${MAX_DX} m before t = ${UNTIL} s (or grains differ)")
  endif()
endforeach()

# Determinism: the same rank grid twice writes the same bits (frames and series).
set(EXTRA ${first_extra})
run_case(${first}_again ${MPIEXEC} --allow-run-as-root --oversubscribe -np ${first_np})
file(GLOB outputs RELATIVE ${WORKDIR}/${first} ${WORKDIR}/${first}/*.vtp ${WORKDIR}/${first}/*.csv)
foreach(f ${outputs})
  file(SHA256 ${WORKDIR}/${first}/${f} a)
  file(SHA256 ${WORKDIR}/${first}_again/${f} b)
  if(NOT a STREQUAL b)
    list(APPEND failed "${first} twice: ${f} differs")
  endif()
endforeach()
list(LENGTH outputs nout)
message(STATUS "${NAME}: ${first} twice, ${nout} files compared")
if(failed)
  string(REPLACE ";" "\n" failed "${failed}")
  message(FATAL_ERROR "${NAME}:\n${failed}")
endif()
