# What the divided-grains scripts (divided_ranks, divided_restart) share: SUMMARY_KEYS (default:
# the grain counts present, lost, in_wellbore, in_fracture, in_box, and bridge for
# bridge.formed), MAX_DT (K: the grains' temperatures of a case with [thermal] compared too) and
# the summary's figures they compare. Lists arrive separated by commas (a ";" does not survive
# add_test's quoting).
string(REPLACE "," ";" SETS "${SETS}")
if(NOT SUMMARY_KEYS)
  set(SUMMARY_KEYS present lost in_wellbore in_fracture in_box bridge)
else()
  string(REPLACE "," ";" SUMMARY_KEYS "${SUMMARY_KEYS}")
endif()
set(dT_args)
set(dT_what)
if(MAX_DT)
  set(dT_args --max-dT ${MAX_DT})
  set(dT_what " or temperatures beyond ${MAX_DT} K")
endif()

# The summary's SUMMARY_KEYS of the run in WORKDIR/label, as "key=value" entries, into `out`.
function(summary_figures label out)
  file(READ ${WORKDIR}/${label}/${NAME}_summary.json j)
  set(figs)
  foreach(k ${SUMMARY_KEYS})
    string(JSON v ERROR_VARIABLE e GET "${j}" grains ${k})
    if(NOT e)
      list(APPEND figs "${k}=${v}")
    endif()
  endforeach()
  string(JSON b ERROR_VARIABLE e GET "${j}" bridge formed)
  list(FIND SUMMARY_KEYS bridge want_bridge)
  if(NOT e AND want_bridge GREATER -1)
    list(APPEND figs "bridge=${b}")
  endif()
  set(${out} "${figs}" PARENT_SCOPE)
endfunction()
