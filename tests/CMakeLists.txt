find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB_RECURSE DEMBOND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER DEMBOND_TEST_SOURCES EXCLUDE REGEX "/sweep/")  # their own program, below
add_executable(dembond_tests ${DEMBOND_TEST_SOURCES})
target_link_libraries(dembond_tests PRIVATE dembond_lib GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(dembond_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(dembond_tests PRIVATE DEMBOND_BINARY="$<TARGET_FILE:dembond>")
add_dependencies(dembond_tests dembond)
gtest_discover_tests(dembond_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The same tests again on the plain serial reference path and on the threaded path with two
# threads (docs/design.md, principle 7; docs/performance.md): the environment picks the path of every
# Simulation the tests build, the CLI's included. (Not under the sanitizers: too slow there.)
if(NOT DEMBOND_SANITIZE)
  add_test(NAME paths.reference COMMAND dembond_tests --gtest_brief=1)
  set_tests_properties(paths.reference PROPERTIES ENVIRONMENT DEMBOND_REFERENCE_PATH=1 TIMEOUT 1800)
  add_test(NAME paths.two_threads COMMAND dembond_tests --gtest_brief=1)
  set_tests_properties(paths.two_threads PROPERTIES ENVIRONMENT DEMBOND_THREADS=2 TIMEOUT 1800)
endif()

# The report (Python + matplotlib, Debian's /usr/bin/python3): built from fixtures and
# rendered in headless Chromium.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.py)
  add_test(NAME report.render COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.py)
  set_tests_properties(report.render PROPERTIES TIMEOUT 300)
endif()
# the seed and size study's table (dembond paper --full) from runs whose numbers are known by hand
add_test(NAME report.seed_study COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_seed_study.py)
set_tests_properties(report.seed_study PROPERTIES TIMEOUT 120 LABELS report)
# what changed since the stored report (report/dembond_report/changes.py, make_report's claims.json):
# hand-made claims records with each kind of change, and make_report.py on two fixture runs
add_test(NAME report.changes COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_changes.py)
set_tests_properties(report.changes PROPERTIES TIMEOUT 120 LABELS report)
# `dembond calibrate`'s convergence plot: only completed evaluations, failed and interrupted ones marked
add_test(NAME report.calibration COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_calibration_report.py)
set_tests_properties(report.calibration PROPERTIES TIMEOUT 120 LABELS report)
# the compaction claims' stored seed study (report/dembond_report/compaction_study.py)
add_test(NAME report.compaction_study COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_compaction_study.py)
set_tests_properties(report.compaction_study PROPERTIES TIMEOUT 120 LABELS report)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/report/test_lab_report.py)
  add_test(NAME report.lab COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_lab_report.py)
  set_tests_properties(report.lab PROPERTIES TIMEOUT 300)
endif()
# docs/lab.md's tables of results against the stored lab.json files (experiments/lab/results/)
add_test(NAME report.lab_doc COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_lab_doc.py)
set_tests_properties(report.lab_doc PROPERTIES TIMEOUT 60 LABELS report)
# `dembond lab --only brazilian --seeds 1`: the disk splits along its diameter
# (not under the sanitizers: a two-minute run there)
if(NOT DEMBOND_SANITIZE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/report/test_lab_e2e.py)
  add_test(NAME report.lab_e2e COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_lab_e2e.py
           $<TARGET_FILE:dembond>)
  set_tests_properties(report.lab_e2e PROPERTIES TIMEOUT 900)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/report/test_paper_e2e.py)
  add_test(NAME report.paper_e2e COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/test_paper_e2e.py
           $<TARGET_FILE:dembond>)
  set_tests_properties(report.paper_e2e PROPERTIES TIMEOUT 600)
endif()

# `dembond sweep` and `dembond calibrate` (tests/sweep/): whole sweeps, an MPI run and a
# calibration through the CLI, about 40 s; their own program, so that the path re-runs of
# dembond_tests above do not repeat them (the cases' engine is covered there).
add_executable(dembond_sweep_tests ${CMAKE_CURRENT_SOURCE_DIR}/sweep/test_sweep.cpp)
target_link_libraries(dembond_sweep_tests PRIVATE dembond_lib GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(dembond_sweep_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(dembond_sweep_tests PRIVATE DEMBOND_BINARY="$<TARGET_FILE:dembond>")
add_dependencies(dembond_sweep_tests dembond)
gtest_discover_tests(dembond_sweep_tests TEST_PREFIX "sweep." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS sweep)
# The Python module (tests/python, pytest; docs/python.md): against the CLI's files, hand-computed
# steps, errors, Ctrl-C and the examples. Only where the module is built: not in the sanitize
# preset, whose ASan-instrumented extension a plain python cannot load (CMakeLists.txt).
if(DEMBOND_PYTHON)
  add_test(NAME python.api COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.api PROPERTIES LABELS python TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DEMBOND_BINARY=$<TARGET_FILE:dembond>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
endif()
# scripts/render on one frame of a real run: ParaView's pvbatch (under xvfb-run without a
# display) draws it, the test checks the picture (tests/render/test_render.py); a skip when
# pvbatch is absent. Not under the sanitizers: ParaView's libraries are not instrumented.
if(NOT DEMBOND_SANITIZE)
  add_test(NAME render.frame COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/render/test_render.py
           $<TARGET_FILE:dembond>)
  set_tests_properties(render.frame PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
# `cmake --install` into a temporary prefix, then from a folder outside the source tree with
# only that prefix: the installed `dembond lab --only brazilian --seeds 1` and `import dembond`
# (tests/install/test_install.py; README.md, "Installing"). Needs the Python module.
if(DEMBOND_PYTHON AND NOT DEMBOND_SANITIZE)
  add_test(NAME install.prefix COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.py
           ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR} ${DEMBOND_PYTHON_INSTALL_DIR} ${PROJECT_VERSION})
  set_tests_properties(install.prefix PROPERTIES LABELS install TIMEOUT 900)
endif()
# the folders' floors: no #include in src/ points up the house (tests/design/test_layers.py)
add_test(NAME design.layers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/design/test_layers.py)
set_tests_properties(design.layers PROPERTIES TIMEOUT 30 LABELS design)
# sizes a reader can hold: files of src/ within 700 lines, functions within 120, no SIMD #if in a function
add_test(NAME design.sizes COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/design/test_sizes.py)
set_tests_properties(design.sizes PROPERTIES TIMEOUT 30 LABELS design)
