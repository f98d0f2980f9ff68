# Bad input: every tests/bad_cases/*.toml must be refused with exit 2 and its expected message.
file(GLOB BRIDGELB_BAD_CASES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bad_cases/*.toml)
foreach(c ${BRIDGELB_BAD_CASES})
  get_filename_component(n ${c} NAME_WE)
  add_test(NAME badinput.${n}
           COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DCASE=${c}
                   -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}/bad_runs/${n} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_bad_case.cmake)
  set_tests_properties(badinput.${n} PROPERTIES LABELS badinput TIMEOUT 300)
endforeach()

# The committed user guide's key tables must match the schema.
add_test(NAME docs.user_guide_in_step
         COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DGUIDE=${CMAKE_SOURCE_DIR}/docs/user-guide.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_user_guide.cmake)
set_tests_properties(docs.user_guide_in_step PROPERTIES LABELS docs)

# The repository stands alone: Markdown links resolve, cited repository paths exist, nothing
# cites the design notes or reference sheet that lived outside it (tools/check_docs.py).
add_test(NAME docs.standalone
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/check_docs.py ${CMAKE_SOURCE_DIR})
set_tests_properties(docs.standalone PROPERTIES LABELS docs)

# compare-drag's command line: options of the other form, an unknown kind and a missing grain
# sample are refused with a message naming them (exit 2; the regular expressions match stderr).
foreach(t "mixed_study_option|--case;a.toml;--unresolved-case;b.toml;--grains-csv;c.csv;--phi;0.1|--phi belongs to the random-configuration form"
          "mixed_mouth_option|--time;0.1|--time belongs to the mouth form"
          "unknown_kind|--kind;sphere|--kind 'sphere' is not known"
          "packing_too_dense|--kind;packing;--phi;0.7|solid fraction 0.7 is outside"
          "bad_base|--base-per-d;0|--base-per-d 0 must be at least 1"
          "missing_sample|--case;a.toml;--unresolved-case;b.toml;--grains-csv;/nonexistent/g.csv|--grains-csv '/nonexistent/g.csv' cannot be read")
  string(REPLACE "|" ";" parts "${t}")
  list(GET parts 0 name)
  list(GET parts -1 expect)
  list(SUBLIST parts 1 -1 rest)
  list(REMOVE_AT rest -1)
  string(REPLACE "," ";" args "${rest}")
  add_test(NAME badinput.compare_drag_${name} COMMAND bridgelb compare-drag ${args})
  set_tests_properties(badinput.compare_drag_${name} PROPERTIES LABELS badinput PASS_REGULAR_EXPRESSION "${expect}")
endforeach()
