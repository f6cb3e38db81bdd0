# Tests that run the accrete binary as a user would.
add_executable(accrete_cli_tests cli_test.cpp run_process.cpp)
target_link_libraries(accrete_cli_tests PRIVATE accrete_test_support GTest::gtest_main)
target_compile_definitions(accrete_cli_tests PRIVATE
  ACCRETE_BINARY="$<TARGET_FILE:accrete>"
  ACCRETE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data"
  ACCRETE_ASSETS="${PROJECT_SOURCE_DIR}/assets"
)
add_dependencies(accrete_cli_tests accrete)
accrete_set_warnings(accrete_cli_tests)
set(ACCRETE_CLI_TEST_ENV "")
if(ACCRETE_SANITIZE)
  set(ACCRETE_CLI_TEST_ENV "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan.supp:print_suppressions=0")
endif()
gtest_discover_tests(accrete_cli_tests PROPERTIES LABELS "cli" ENVIRONMENT "${ACCRETE_CLI_TEST_ENV}"
                     DISCOVERY_TIMEOUT 60)

# `accrete render` against golden images (skipped without EGL).
add_executable(accrete_cli_screenshots cli_screenshot_test.cpp run_process.cpp)
target_link_libraries(accrete_cli_screenshots PRIVATE accrete_test_support accrete_golden)
target_compile_definitions(accrete_cli_screenshots PRIVATE
  ACCRETE_BINARY="$<TARGET_FILE:accrete>"
  ACCRETE_ASSETS="${PROJECT_SOURCE_DIR}/assets"
)
add_dependencies(accrete_cli_screenshots accrete)
accrete_set_warnings(accrete_cli_screenshots)
add_test(NAME cli_screenshots
  COMMAND accrete_cli_screenshots ${CMAKE_CURRENT_SOURCE_DIR}/golden
          ${CMAKE_CURRENT_BINARY_DIR}/screenshot-failures)
set_tests_properties(cli_screenshots PROPERTIES SKIP_RETURN_CODE 77 LABELS "screenshot" TIMEOUT 180)

# The GUI opens, plans the bundled model and closes (under Xvfb; skipped without xvfb-run).
add_test(NAME gui_smoke
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gui_smoke.sh $<TARGET_FILE:accrete> ${PROJECT_SOURCE_DIR}/assets/hook.stl)
set_tests_properties(gui_smoke PROPERTIES SKIP_RETURN_CODE 77 LABELS "gui" TIMEOUT 120)
