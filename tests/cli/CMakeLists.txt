# The bundled model planned with the default options and verified, once: the CLI tests that read
# a plan copy it, and the machine checks read it.
set(ACCRETE_DEFAULT_PLAN ${CMAKE_CURRENT_BINARY_DIR}/default-plan.accrete)
add_test(NAME plan_default_model
  COMMAND sh -c "\"$0\" plan \"$1\" --out \"$2\" --quiet; s=$?; [ $s -eq 0 ] || [ $s -eq 4 ]"
          $<TARGET_FILE:accrete> ${PROJECT_SOURCE_DIR}/assets/hook.stl ${ACCRETE_DEFAULT_PLAN})
set_tests_properties(plan_default_model PROPERTIES FIXTURES_SETUP default_plan LABELS "machine")

# Tests that run the accrete binary as a user would.
add_executable(accrete_cli_tests cli_test.cpp run_process.cpp)
target_link_libraries(accrete_cli_tests PRIVATE accrete_test_support GTest::gtest_main)
target_compile_definitions(accrete_cli_tests PRIVATE
  ACCRETE_BINARY="$<TARGET_FILE:accrete>"
  ACCRETE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data"
  ACCRETE_ASSETS="${PROJECT_SOURCE_DIR}/assets"
  ACCRETE_DEFAULT_PLAN="${ACCRETE_DEFAULT_PLAN}"
)
add_dependencies(accrete_cli_tests accrete)
accrete_set_warnings(accrete_cli_tests)
# (An empty value would shift the property list, so ENVIRONMENT is only given when set.)
set(ACCRETE_CLI_TEST_PROPERTIES LABELS cli FIXTURES_REQUIRED default_plan)
if(ACCRETE_SANITIZE)
  list(APPEND ACCRETE_CLI_TEST_PROPERTIES ENVIRONMENT
       "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan.supp:print_suppressions=0")
endif()
gtest_discover_tests(accrete_cli_tests PROPERTIES ${ACCRETE_CLI_TEST_PROPERTIES}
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

# Scripted GUI sessions against golden images of the window (under Xvfb; skipped without it).
find_program(ACCRETE_XVFB_RUN xvfb-run)
if(NOT ACCRETE_XVFB_RUN)
  set(ACCRETE_XVFB_RUN "")
endif()
add_executable(accrete_gui_script_test gui_script_test.cpp run_process.cpp)
target_link_libraries(accrete_gui_script_test PRIVATE accrete_test_support accrete_golden)
target_compile_definitions(accrete_gui_script_test PRIVATE
  ACCRETE_XVFB_RUN="${ACCRETE_XVFB_RUN}"
  ACCRETE_BINARY="$<TARGET_FILE:accrete>"
  ACCRETE_ASSETS="${PROJECT_SOURCE_DIR}/assets"
)
add_dependencies(accrete_gui_script_test accrete)
accrete_set_warnings(accrete_gui_script_test)
add_test(NAME gui_script
  COMMAND accrete_gui_script_test ${CMAKE_CURRENT_SOURCE_DIR}/golden
          ${CMAKE_CURRENT_BINARY_DIR}/screenshot-failures)
set_tests_properties(gui_script PROPERTIES SKIP_RETURN_CODE 77 LABELS "gui" TIMEOUT 240)

# The window's Open, drops and Export against `accrete plan` (under Xvfb; skipped without it).
# The drops come from a small XDND source of our own, as a file manager would send them.
find_package(X11)
set(ACCRETE_XDND_DROP "")
if(X11_FOUND)
  add_executable(accrete_xdnd_drop xdnd_drop.cpp)
  target_link_libraries(accrete_xdnd_drop PRIVATE X11::X11)
  accrete_set_warnings(accrete_xdnd_drop)
  set(ACCRETE_XDND_DROP "$<TARGET_FILE:accrete_xdnd_drop>")
endif()
add_executable(accrete_gui_export_test gui_export_test.cpp run_process.cpp)
target_link_libraries(accrete_gui_export_test PRIVATE accrete_test_support accrete_render)
target_compile_definitions(accrete_gui_export_test PRIVATE
  ACCRETE_XVFB_RUN="${ACCRETE_XVFB_RUN}"
  ACCRETE_BINARY="$<TARGET_FILE:accrete>"
  ACCRETE_ASSETS="${PROJECT_SOURCE_DIR}/assets"
  ACCRETE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data"
  ACCRETE_XDND_DROP="${ACCRETE_XDND_DROP}"
)
add_dependencies(accrete_gui_export_test accrete)
if(X11_FOUND)
  add_dependencies(accrete_gui_export_test accrete_xdnd_drop)
endif()
accrete_set_warnings(accrete_gui_export_test)
add_test(NAME gui_export COMMAND accrete_gui_export_test)
set_tests_properties(gui_export PROPERTIES SKIP_RETURN_CODE 77 LABELS "gui" TIMEOUT 300)

# The GUI opens, plans the bundled model and closes (under Xvfb; skipped without xvfb-run).
add_test(NAME gui_smoke
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gui_smoke.sh $<TARGET_FILE:accrete> ${PROJECT_SOURCE_DIR}/assets/hook.stl)
set_tests_properties(gui_smoke PROPERTIES SKIP_RETURN_CODE 77 LABELS "gui" TIMEOUT 120)

# Independent checks of the machine outputs of the default model, where their programs are
# installed: the UR5 configurations through Orocos KDL's forward kinematics (python3-pykdl),
# the 5-axis G-code through LinuxCNC's stand-alone RS274NGC interpreter (linuxcnc-uspace).
find_program(ACCRETE_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(ACCRETE_SYSTEM_PYTHON)
  add_test(NAME ur5_fk_pykdl
    COMMAND ${ACCRETE_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/tools/check_ur5_pykdl.py
            ${ACCRETE_DEFAULT_PLAN})
  set_tests_properties(ur5_fk_pykdl PROPERTIES FIXTURES_REQUIRED default_plan SKIP_RETURN_CODE 77
                       LABELS "machine")
endif()
add_test(NAME gcode_linuxcnc
  COMMAND sh -c "command -v rs274 >/dev/null || exit 77; exec \"$0\" \"$1\""
          ${PROJECT_SOURCE_DIR}/tests/tools/check_gcode_linuxcnc.sh
          ${ACCRETE_DEFAULT_PLAN}/print.gcode)
set_tests_properties(gcode_linuxcnc PROPERTIES FIXTURES_REQUIRED default_plan SKIP_RETURN_CODE 77
                     LABELS "machine")
