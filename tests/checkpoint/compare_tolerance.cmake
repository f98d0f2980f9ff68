# bridgelb checkpoint compare --tolerance/--part: two runs of the resolved settling case whose
# gravity differs in the 14th digit. Their checkpoints differ bitwise (exit 1); within 1e-9 of
# each dataset's largest value the grains and the coupling's state agree (exit 0, "identical
# within"), the grains alone too (--part dem); within 1e-18 they do not (exit 1, naming a
# dataset); the whole files do not within 1e-9 either: their driver parts hold the two cases
# (the case hash differs); an unknown part is an input error naming the parts (exit 2).
#   cmake -DBRIDGELB=... -DCASE=... -DWORKDIR=... -P compare_tolerance.cmake
file(REMOVE_RECURSE ${WORKDIR})
foreach(run a b)
  if(run STREQUAL a)
    set(g "[0.0,0.0,-9.81]")
  else()
    set(g "[0.0,0.0,-9.8100000000001]")
  endif()
  execute_process(COMMAND ${BRIDGELB} run ${CASE} --quiet --threads 1 --set geometry.gravity=${g}
                          --set checkpoint.every_steps=4 --out ${WORKDIR}/${run}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "run ${run}: exit ${rc}\n${out}\n${err}")
  endif()
endforeach()
set(fa ${WORKDIR}/a/checkpoints/coupled_settling_step0000000004.h5)
set(fb ${WORKDIR}/b/checkpoints/coupled_settling_step0000000004.h5)
function(expect want pattern)  # ARGN: the compare options
  execute_process(COMMAND ${BRIDGELB} checkpoint compare ${fa} ${fb} ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "compare ${ARGN}: exit ${rc}: ${out}${err}")
  if(NOT rc EQUAL want OR NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "compare ${ARGN}: exit ${rc} (want ${want}, output matching '${pattern}'):\n${out}${err}")
  endif()
endfunction()
expect(1 "difference\\(s\\)")
expect(0 "identical within 1e-09" --tolerance 1e-9 --part dem --part coupling)
expect(0 "identical within 1e-09" --tolerance 1e-9 --part dem)
expect(1 "differ by more than 1e-18" --tolerance 1e-18 --part dem)
expect(1 "case_hash" --tolerance 1e-9)
expect(2 "has no such part \\(it has: coupling, dem, driver\\)" --tolerance 1e-9 --part nope)
