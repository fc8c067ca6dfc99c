# End-to-end tests of the command-line tool (bad input, outputs, demo).
add_test(NAME cli_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input_test.sh $<TARGET_FILE:shoal>)
set_tests_properties(cli_bad_input PROPERTIES LABELS "cli" TIMEOUT 120)
add_test(NAME cli_train_and_formation COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_run_test.sh $<TARGET_FILE:shoal>)
set_tests_properties(cli_train_and_formation PROPERTIES LABELS "cli" TIMEOUT 300)
