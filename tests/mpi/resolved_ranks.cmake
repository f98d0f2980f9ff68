# Runs a resolved coupled case on one rank (the plain program) and under mpirun with each of
# CONFIGS ("NP" automatic grid, "NP:AxBxC" a given one). The immersed boundary's sums over the
# ranks are added in another order than one rank adds them, so a run agrees with the one-rank run
# to round-off, not bit for bit: every run checkpoints at step EVERY, and its grains (the /dem
# part: x, v, ω, contact springs, the hydrodynamic loads of the last step; PARTS: others too)
# must be the one-rank run's within TOLERANCE of each dataset's largest |value| (bridgelb checkpoint compare
# --tolerance), with the same grains injected and present.
#   cmake -DBRIDGELB=... -DMPIEXEC=... -DCASE=... -DNAME=... -DWORKDIR=... -DCONFIGS=2,4:2x2x1
#         -DEVERY=480 -DTOLERANCE=1e-9 [-DPARTS=dem,thermal] [-DSETS=key=value,...]
#         -P resolved_ranks.cmake
# (PARTS: the checkpoint's parts compared, default dem)
string(REPLACE "," ";" CONFIGS "${CONFIGS}")
if(NOT PARTS)
  set(PARTS dem)
endif()
string(REPLACE "," ";" PARTS "${PARTS}")
set(part_args)
foreach(p ${PARTS})
  list(APPEND part_args --part ${p})
endforeach()
string(REPLACE "," ";" SETS "${SETS}")
list(APPEND SETS checkpoint.every_steps=${EVERY} output.vtk=false)
include(${CMAKE_CURRENT_LIST_DIR}/ranks_common.cmake)
string(LENGTH "${EVERY}" width)
math(EXPR pad "10 - ${width}")
string(REPEAT "0" ${pad} zeros)
set(ckpt checkpoints/${NAME}_step${zeros}${EVERY}.h5)

function(run_one label)  # ARGN: the command before "run"
  run_case(${label} ${ARGN})
  file(READ ${WORKDIR}/${label}/${NAME}_summary.json js)
  string(JSON inj GET "${js}" grains injected)
  string(JSON present GET "${js}" grains present)
  set(figures "injected=${inj} present=${present}" PARENT_SCOPE)
  if(NOT EXISTS ${WORKDIR}/${label}/${ckpt})
    message(FATAL_ERROR "${NAME} ${label}: no checkpoint ${ckpt}")
  endif()
endfunction()

set(EXTRA)
run_one(ranks1)
set(ref "${figures}")
message(STATUS "${NAME}: 1 rank: ${ref}")
set(failed "")
foreach(cfg ${CONFIGS})
  parse_config(${cfg})
  run_one(${label} ${MPIEXEC} --allow-run-as-root --oversubscribe -np ${np})
  execute_process(COMMAND ${BRIDGELB} checkpoint compare ${WORKDIR}/ranks1/${ckpt} ${WORKDIR}/${label}/${ckpt}
                          ${part_args} --tolerance ${TOLERANCE}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(STRIP "${out}" out)
  message(STATUS "${NAME}: ${label}: ${figures}; ${out}")
  if(NOT figures STREQUAL ref)
    list(APPEND failed "${label}: ${figures}")
  endif()
  if(NOT rc EQUAL 0)
    list(APPEND failed "${label}: grains beyond ${TOLERANCE} of one rank's:\n${out}${err}")
  endif()
endforeach()
if(failed)
  string(REPLACE ";" "\n" failed "${failed}")
  message(FATAL_ERROR "${NAME}: not the one-rank run (${ref}):\n${failed}")
endif()
