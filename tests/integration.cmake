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
