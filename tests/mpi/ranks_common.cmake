# What the rank-comparison scripts (compare_ranks, coupled_ranks, dem_ranks) share: the --set
# arguments from SETS, a run of CASE into WORKDIR/LABEL under a launcher, and the parse of one
# CONFIGS entry ("NP" the automatic grid, "NP:AxBxC" a given one).
set(set_args)
foreach(s ${SETS})
  list(APPEND set_args --set ${s})
endforeach()
file(REMOVE_RECURSE ${WORKDIR})

# Runs CASE with the --set arguments and EXTRA into WORKDIR/label; ARGN: the command before
# "run" (the launcher; none for one rank). A failed run stops the test with its output.
function(run_case label)
  execute_process(COMMAND ${ARGN} ${BRIDGELB} run ${CASE} ${set_args} ${EXTRA} --out ${WORKDIR}/${label} --quiet
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NAME} ${label}: exit ${rc}\n${out}\n${err}")
  endif()
endfunction()

# One CONFIGS entry: sets np, label (ranksNP or ranksNP_AxBxC) and EXTRA (--ranks-grid AxBxC or
# nothing) in the caller's scope.
macro(parse_config cfg)
  string(REPLACE ":" ";" parts ${cfg})
  list(GET parts 0 np)
  set(EXTRA)
  set(label ranks${np})
  list(LENGTH parts nparts)
  if(nparts GREATER 1)
    list(GET parts 1 grid)
    set(EXTRA --ranks-grid ${grid})
    set(label ranks${np}_${grid})
  endif()
endmacro()
