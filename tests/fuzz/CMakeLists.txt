# libFuzzer targets for every reader of user files: the model loaders and the plan folder's
# readers. Built in a configuration of their own (clang, -DACCRETE_FUZZ=ON, with
# ACCRETE_SANITIZE for AddressSanitizer and UndefinedBehaviorSanitizer); each is a CTest test
# (label "fuzz") that runs its target for ACCRETE_FUZZ_SECONDS from the seeds in corpus/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ACCRETE_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()
set(ACCRETE_FUZZ_SECONDS 30 CACHE STRING "How long each fuzz test runs")

# Coverage guidance for our own code; CGAL's translation units stay uninstrumented
# (core/CMakeLists.txt turns every sanitizer off there).
target_compile_options(accrete_core PRIVATE -fsanitize=fuzzer-no-link)

add_library(accrete_fuzz_input STATIC fuzz_input.cpp)
target_include_directories(accrete_fuzz_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

function(accrete_add_fuzzer name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE accrete_core accrete_fuzz_input)
  accrete_set_warnings(${name})
  # New inputs go to a working corpus in the build tree; the seeds are only read.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME ${name}
           # A single allocation is a finding from 16 GB: assimp's process is bounded to 2 GB and
           # more by mesh_io.cpp, and fails on its own below that; RSS over 2 GB is a finding.
           COMMAND ${name} -max_total_time=${ACCRETE_FUZZ_SECONDS} -timeout=20 -rss_limit_mb=2048
                   -malloc_limit_mb=16384
                   -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}-
                   ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 600
    ENVIRONMENT "TMPDIR=${CMAKE_CURRENT_BINARY_DIR}/work;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan.supp:print_suppressions=0")
endfunction()

foreach(format stl obj ply off 3mf)
  accrete_add_fuzzer(fuzz_model_${format} fuzz_model.cpp "-DACCRETE_FUZZ_EXTENSION=\".${format}\"")
endforeach()
foreach(file report.json voxels.ply layers.ply toolpaths.csv joints.csv robot.script print.gcode)
  string(REPLACE "." "_" name ${file})
  accrete_add_fuzzer(fuzz_${name} fuzz_plan_file.cpp "-DACCRETE_FUZZ_PLAN_FILE=\"${file}\"")
endforeach()
