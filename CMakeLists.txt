cmake_minimum_required(VERSION 3.25)
project(dembond VERSION 0.1.0 LANGUAGES CXX)

option(DEMBOND_TESTS "Build the test suite" ON)
option(DEMBOND_BENCH "Build the Google Benchmark micro-benchmarks" ON)
set(DEMBOND_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(DEMBOND_FUZZ "Build the libFuzzer drivers (clang only; scripts/fuzz)" OFF)
option(DEMBOND_NATIVE "Optimise for the building machine's processor (-march=native); results do not change" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_compile_options(-Wall -Wextra)
# The threaded path repeats the serial path's arithmetic to the bit (docs/performance.md), and
# tests compare engine results with their own arithmetic: no contraction of a*b+c into fused
# multiply-adds, whatever the target processor offers. So -march=native changes speed only.
add_compile_options(-ffp-contract=off)
# sqrt need not set errno (nothing reads it): no test and call around every square root; the
# values are the same.
add_compile_options(-fno-math-errno)
if(DEMBOND_NATIVE)
  add_compile_options(-march=native)
endif()
if(DEMBOND_SANITIZE)
  add_compile_options(-fsanitize=${DEMBOND_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DEMBOND_SANITIZE})
endif()

if(DEMBOND_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DEMBOND_FUZZ needs clang (libFuzzer): CXX=clang++ cmake -DDEMBOND_FUZZ=ON ...")
  endif()
  # coverage for libFuzzer in every object, with AddressSanitizer and UBSan
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # the binary snapshots (src/output/vtk_writer.cpp)

# The engine library: one folder per duty under src/ (see docs/design.md).
file(GLOB_RECURSE DEMBOND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dembond_lib STATIC ${DEMBOND_SOURCES})
target_include_directories(dembond_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dembond_lib PUBLIC fmt::fmt Threads::Threads
                                  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_compile_definitions(dembond_lib PUBLIC DEMBOND_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(dembond_lib PRIVATE DEMBOND_VERSION="${PROJECT_VERSION}")

# Optional: MPI for `mpirun dembond sweep` (src/run/farm/farm.cpp); without it sweeps run in one
# process and say so under mpirun. NLopt: the optimiser of `dembond calibrate`.
find_package(MPI COMPONENTS CXX)  # the C API, called from C++
if(MPI_CXX_FOUND)
  target_link_libraries(dembond_lib PRIVATE MPI::MPI_CXX)
  target_compile_definitions(dembond_lib PRIVATE DEMBOND_HAVE_MPI=1)
endif()
find_package(NLopt REQUIRED)
target_link_libraries(dembond_lib PRIVATE NLopt::nlopt)

# `cmake --install build/release [--prefix P]` (README.md, "Installing"): the CLI in P/bin, what
# it runs and reads (the shipped experiments, the report scripts) in P/share/dembond, laid out
# as in the source tree, README.md, docs/ and examples/ in P/share/doc/dembond, the Python package in
# python/CMakeLists.txt's DEMBOND_PYTHON_INSTALL_DIR. The CLI finds P/share/dembond from its
# own path (apps/dembond/main.cpp, source_dir), so a moved prefix works too.
include(GNUInstallDirs)
set(DEMBOND_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/dembond)
file(RELATIVE_PATH DEMBOND_DATA_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/dembond)

add_executable(dembond apps/dembond/main.cpp)
target_compile_definitions(dembond PRIVATE DEMBOND_DATA_FROM_BIN="${DEMBOND_DATA_FROM_BIN}")
install(TARGETS dembond RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY experiments DESTINATION ${DEMBOND_INSTALL_DATADIR} PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY report DESTINATION ${DEMBOND_INSTALL_DATADIR} FILES_MATCHING PATTERN "*.py" PATTERN "*.md"
        PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DOCDIR})  # docs/ beside README.md: its links hold
install(DIRECTORY examples DESTINATION ${CMAKE_INSTALL_DOCDIR} PATTERN "__pycache__" EXCLUDE)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
target_link_libraries(dembond PRIVATE dembond_lib CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(dembond PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# `dembond --version`: the commit the binary was built from, looked up at every build
# (cmake/write_commit.cmake), not only when CMake configures
set(DEMBOND_COMMIT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/dembond_commit.hpp)
add_custom_target(dembond_commit
                  COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${DEMBOND_COMMIT_HEADER}
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/write_commit.cmake
                  BYPRODUCTS ${DEMBOND_COMMIT_HEADER} VERBATIM)
add_dependencies(dembond dembond_commit)
target_include_directories(dembond PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(dembond PRIVATE DEMBOND_VERSION="${PROJECT_VERSION}" DEMBOND_BUILD_TYPE="$<CONFIG>")

# `import dembond` (python/, docs/python.md) when pybind11 and Python's headers are found. Not
# with sanitizers (the sanitize preset) or the fuzzer: an ASan-instrumented extension cannot
# be loaded by a plain python.
if(NOT DEMBOND_SANITIZE AND NOT DEMBOND_FUZZ)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's python, which sees Debian's numpy and pytest
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    set_target_properties(dembond_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into a shared module
    add_subdirectory(python)
    set(DEMBOND_PYTHON ON)
  else()
    message(STATUS "pybind11 or Python headers not found: no Python module (scripts/setup-deps installs them)")
  endif()
endif()

if(DEMBOND_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEMBOND_TESTS OR DEMBOND_FUZZ)
  add_subdirectory(fuzz)
endif()
if(DEMBOND_BENCH)
  add_subdirectory(bench)
endif()
