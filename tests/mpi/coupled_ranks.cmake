# Runs a coupled case (unresolved or resolved) on one rank (the plain program) and under mpirun with each of
# CONFIGS ("NP" automatic grid, "NP:AxBxC" a given one), and requires the run of every config to
# be the one-rank run bit for bit: the summaries' grains_digest (x, v, ω of every grain) and
# populations_digest (every cell's populations) equal, the same grains injected and present (with
# [thermal]: the temperature's digest, the hottest grain and the activations too), and
# each of FILES (the loss-rate series, the grains CSV: written by rank 0) byte for byte the same.
#   cmake -DBRIDGELB=... -DMPIEXEC=... -DCASE=... -DNAME=... -DWORKDIR=... -DCONFIGS=2,4,4:2x2x1
#         -DFILES=NAME_loss.csv,NAME_grains.csv [-DSETS=key=value,...] -P coupled_ranks.cmake
# (lists separated by commas: a ";" does not survive add_test's quoting)
string(REPLACE "," ";" CONFIGS "${CONFIGS}")
string(REPLACE "," ";" SETS "${SETS}")
string(REPLACE "," ";" FILES "${FILES}")
include(${CMAKE_CURRENT_LIST_DIR}/ranks_common.cmake)

function(run_one label)  # ARGN: the command before "run"
  run_case(${label} ${ARGN})
  file(READ ${WORKDIR}/${label}/${NAME}_summary.json js)
  set(figures)
  foreach(key grains_digest populations_digest "grains;injected" "grains;present" "bridge;formed" "grains;mean_velocity_m_s;2"
              "thermal;populations_digest" "thermal;grains;max_temperature_K" "thermal;activated")
    string(REPLACE ";" " " k "${key}")
    string(JSON v ERROR_VARIABLE missing GET "${js}" ${key})
    if(missing)
      set(v "-")
    endif()
    list(APPEND figures "${k}=${v}")
  endforeach()
  set(figures "${figures}" PARENT_SCOPE)
endfunction()

set(EXTRA)
run_one(ranks1)
set(ref "${figures}")
message(STATUS "${NAME}: 1 rank: ${ref}")
set(failed "")
foreach(cfg ${CONFIGS})
  parse_config(${cfg})
  run_one(${label} ${MPIEXEC} --allow-run-as-root --oversubscribe -np ${np})
  message(STATUS "${NAME}: ${label}: ${figures}")
  if(NOT figures STREQUAL ref)
    list(APPEND failed "${label}: ${figures}")
  endif()
  foreach(f ${FILES})
    file(SHA256 ${WORKDIR}/ranks1/${f} a)
    file(SHA256 ${WORKDIR}/${label}/${f} b)
    if(NOT a STREQUAL b)
      list(APPEND failed "${label}: ${f} differs from one rank's")
    endif()
  endforeach()
endforeach()
if(failed)
  string(REPLACE ";" "\n" failed "${failed}")
  message(FATAL_ERROR "${NAME}: not the one-rank run (${ref}):\n${failed}")
endif()
