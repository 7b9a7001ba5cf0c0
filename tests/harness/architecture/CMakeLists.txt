# The layering of docs/architecture.md, checked on the real tree, and the check itself checked: a small
# tree whose lower modules include higher ones must fail, and one whose arrows point down must pass.
set(check ${PROJECT_SOURCE_DIR}/scripts/cmake/check_layers.cmake)
add_test(NAME architecture.layers COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${check})
add_test(NAME architecture.check_refuses_upward_includes
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/upward -P ${check})
set_tests_properties(architecture.check_refuses_upward_includes PROPERTIES
  PASS_REGULAR_EXPRESSION "3 include\\(s\\) break the layering")
add_test(NAME architecture.check_accepts_downward_includes
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/downward -P ${check})
