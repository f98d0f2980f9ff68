# Restart across rank counts: a run stopped and restarted along a chain of rank counts (STAGES,
# e.g. "1;2;4;1": the first stage starts afresh, each later one restarts from the checkpoint the
# one before wrote) must end with the populations of one straight run on one rank, bit for bit
# (the summaries' populations_digest). Each stage runs EVERY more steps and checkpoints at its
# end; a checkpoint holds the whole lattice per cell (io::FluidCells), whichever ranks wrote it.
#   cmake -DBRIDGELB=... -DMPIEXEC=... -DCASE=... -DNAME=<simulation.name> -DWORKDIR=...
#         -DEVERY=<steps per stage> -DSTAGES="1;2;4;1" [-DSETS="key=value;..."] -P restart_chain.cmake
# The dry DEM mode (its run length is a time): -DLENGTH_KEY=dem.end_time -DLENGTH_SUFFIX=e-6 (the
# step count times dt = 1 µs) -DDIGEST=grains_digest; -DAGAIN=<stage> runs that stage a second
# time and requires its checkpoint to be bitwise the first's (bridgelb checkpoint compare). A
# stage "NP:AxBxC" runs on the rank grid AxBxC (--ranks-grid). DIGEST may name several of the
# summary's digests ("populations_digest;grains_digest": a coupled run), and
# -DSUMMARY_KEYS="study;grains" adds those summary entries (as JSON text) to what must agree.
if(NOT LENGTH_KEY)
  set(LENGTH_KEY simulation.steps)
endif()
if(NOT DIGEST)
  set(DIGEST populations_digest)
endif()
set(set_args)
foreach(s ${SETS})
  list(APPEND set_args --set ${s})
endforeach()
file(REMOVE_RECURSE ${WORKDIR})
list(LENGTH STAGES nstages)
math(EXPR total "${EVERY} * ${nstages}")

function(run_stage label stage steps)  # ARGN: extra arguments (--restart FILE)
  string(REPLACE ":" ";" parts ${stage})
  list(GET parts 0 np)
  set(launcher)
  if(np GREATER 1)
    set(launcher ${MPIEXEC} --allow-run-as-root --oversubscribe -np ${np})
  endif()
  set(grid_args)
  list(LENGTH parts nparts)
  if(nparts GREATER 1)
    list(GET parts 1 grid)
    set(grid_args --ranks-grid ${grid})
  endif()
  execute_process(COMMAND ${launcher} ${BRIDGELB} run ${CASE} ${set_args} --set ${LENGTH_KEY}=${steps}${LENGTH_SUFFIX}
                          --set checkpoint.every_steps=${EVERY} --set checkpoint.keep=10
                          --out ${WORKDIR}/${label} --quiet ${grid_args} ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NAME} ${label}: exit ${rc}\n${out}\n${err}")
  endif()
  file(READ ${WORKDIR}/${label}/${NAME}_summary.json js)
  set(d)
  foreach(key ${DIGEST})
    string(JSON one GET "${js}" ${key})
    string(APPEND d "${one}")
  endforeach()
  foreach(key ${SUMMARY_KEYS})
    string(JSON one GET "${js}" ${key})
    string(APPEND d "|${key}=${one}")
  endforeach()
  # The thermal lattice's digest joins the fluid's where the case has one.
  string(JSON dt ERROR_VARIABLE no_thermal GET "${js}" thermal populations_digest)
  if(NOT no_thermal)
    set(d "${d}+${dt}")
  endif()
  set(digest ${d} PARENT_SCOPE)
endfunction()

run_stage(straight 1 ${total})
set(ref ${digest})
message(STATUS "${NAME}: straight on 1 rank, ${total} steps, digest ${ref}")
set(steps 0)
set(restart)
set(k 0)
foreach(stage ${STAGES})
  string(REPLACE ":" "_" np ${stage})
  math(EXPR steps "${steps} + ${EVERY}")
  run_stage(stage${k}_ranks${np} ${stage} ${steps} ${restart})
  message(STATUS "${NAME}: stage ${k} on ${np} rank(s) to step ${steps}, digest ${digest}")
  file(GLOB ck ${WORKDIR}/stage${k}_ranks${np}/checkpoints/${NAME}_step*.h5)
  list(FILTER ck INCLUDE REGEX "_step0*${steps}\\.h5$")
  if(NOT ck)
    message(FATAL_ERROR "${NAME}: stage ${k} wrote no checkpoint of step ${steps}")
  endif()
  if(DEFINED AGAIN AND k EQUAL AGAIN)
    run_stage(stage${k}_ranks${np}_again ${stage} ${steps} ${restart})
    file(GLOB ck2 ${WORKDIR}/stage${k}_ranks${np}_again/checkpoints/${NAME}_step*.h5)
    list(FILTER ck2 INCLUDE REGEX "_step0*${steps}\\.h5$")
    execute_process(COMMAND ${BRIDGELB} checkpoint compare ${ck} ${ck2}
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "${NAME}: stage ${k} on ${np} rank(s) twice: the checkpoints differ\n${out}${err}")
    endif()
    message(STATUS "${NAME}: stage ${k} on ${np} rank(s) twice, checkpoints bitwise equal")
  endif()
  set(restart --restart ${ck})
  math(EXPR k "${k} + 1")
endforeach()
if(NOT digest STREQUAL ref)
  message(FATAL_ERROR "${NAME}: the chain ${STAGES} ends with digest ${digest}, the straight run with ${ref}")
endif()
message(STATUS "${NAME}: chain ${STAGES} bitwise the straight run")
