cmake_minimum_required(VERSION 3.22)
project(auvtrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AUVTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AUVTRACK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(AUVTRACK_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(AUVTRACK_WITH_TORCH "Build the learning code (rl/, needs libtorch-dev)" ON)
# Fuzz targets (fuzz/, docs/reliability.md): a clang build of its own (scripts/fuzz.sh) in which
# every library source is instrumented for libFuzzer's coverage, ASan and UBSan.
option(AUVTRACK_FUZZ "Build the fuzz targets of fuzz/ (clang, libFuzzer)" OFF)

set(AUVTRACK_WARNINGS -Wall -Wextra -Wpedantic -Werror)
if(AUVTRACK_FUZZ)
  if(AUVTRACK_SANITIZE)
    message(FATAL_ERROR "AUVTRACK_FUZZ already builds with ASan and UBSan; leave AUVTRACK_SANITIZE off")
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AUVTRACK_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake ...")
  endif()
  # -Werror is enforced by the GCC builds; clang's different warning set must not stop a run.
  list(REMOVE_ITEM AUVTRACK_WARNINGS -Werror)
  # Undefined behaviour aborts, so that libFuzzer records it as a crash with its input.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AUVTRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
if(AUVTRACK_FUZZ)
  # toml++ compiled into our code (header-only) rather than Debian's GCC-built libtomlplusplus.so:
  # the TOML parser then carries coverage and sanitizer instrumentation like our loaders.
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  target_compile_definitions(tomlplusplus::tomlplusplus INTERFACE TOML_HEADER_ONLY=1)
endif()
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
# The NetCDF C library (libnetcdf-dev): the data-I/O layer src/io/ (the gridded current's reader
# and the field export's writer); zlib (zlib1g-dev) for the CRC-32 of a scenario's NetCDF file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
find_package(ZLIB REQUIRED)

# Core library: io, config, sim, env, control, eval, report. No torch here (only rl/ may include
# it).
file(GLOB AUVTRACK_CORE_SOURCES CONFIGURE_DEPENDS
  src/core/*.cpp src/io/*.cpp src/config/*.cpp src/sim/*.cpp src/env/*.cpp
  src/control/*.cpp src/eval/*.cpp src/report/*.cpp)
# The built-in scenarios are the files scenarios/*.toml, embedded as string literals
# (cmake/embed_scenarios.cmake); a file added, removed or edited regenerates the source.
file(GLOB AUVTRACK_SCENARIO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.toml)
set(AUVTRACK_SCENARIO_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/scenario_presets.cpp)
add_custom_command(OUTPUT ${AUVTRACK_SCENARIO_SOURCE}
  COMMAND ${CMAKE_COMMAND} -DSCENARIO_DIR=${CMAKE_CURRENT_SOURCE_DIR}/scenarios
    -DOUTPUT=${AUVTRACK_SCENARIO_SOURCE} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${AUVTRACK_SCENARIO_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  COMMENT "Embedding scenarios/*.toml" VERBATIM)
# report.html (docs/report.md) inlines the page's own script (report-assets/report.{js,css}) and
# the charting library uPlot, which `npm ci` installs into the build folder at configure time at
# the version report-assets/package-lock.json pins. Without npm, or when the install fails (no
# registry), the build goes on and the reports say that they have no interactive charts.
option(AUVTRACK_REPORT_CHARTS "Inline the charting library (npm ci at configure time) into report.html" ON)
set(AUVTRACK_REPORT_NPM_DIR ${CMAKE_CURRENT_BINARY_DIR}/report-assets)
set(AUVTRACK_CHART_DIR "")
if(AUVTRACK_REPORT_CHARTS)
  find_program(AUVTRACK_NPM npm)
  if(AUVTRACK_NPM)
    file(MAKE_DIRECTORY ${AUVTRACK_REPORT_NPM_DIR})
    configure_file(report-assets/package.json ${AUVTRACK_REPORT_NPM_DIR}/package.json COPYONLY)
    configure_file(report-assets/package-lock.json ${AUVTRACK_REPORT_NPM_DIR}/package-lock.json
      COPYONLY)
    file(SHA256 ${CMAKE_CURRENT_SOURCE_DIR}/report-assets/package-lock.json lock_hash)
    set(stamp ${AUVTRACK_REPORT_NPM_DIR}/npm-ci.stamp)
    set(installed "")
    if(EXISTS ${stamp})
      file(READ ${stamp} installed)
    endif()
    if(NOT installed STREQUAL lock_hash)
      message(STATUS "report.html: npm ci (uPlot, playwright-core) in ${AUVTRACK_REPORT_NPM_DIR}")
      execute_process(COMMAND ${AUVTRACK_NPM} ci --ignore-scripts --no-audit --no-fund
        WORKING_DIRECTORY ${AUVTRACK_REPORT_NPM_DIR} RESULT_VARIABLE npm_result
        OUTPUT_QUIET ERROR_VARIABLE npm_error)
      if(npm_result EQUAL 0)
        file(WRITE ${stamp} "${lock_hash}")
      else()
        message(WARNING "report.html: npm ci failed (${npm_error}); reports are built without "
          "interactive charts")
      endif()
    endif()
    if(EXISTS ${AUVTRACK_REPORT_NPM_DIR}/node_modules/uplot/dist/uPlot.iife.min.js
        AND EXISTS ${stamp})
      set(AUVTRACK_CHART_DIR ${AUVTRACK_REPORT_NPM_DIR}/node_modules/uplot)
    endif()
  else()
    message(STATUS "report.html: npm not found; reports are built without interactive charts")
  endif()
endif()
set(AUVTRACK_REPORT_ASSETS_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.cpp)
set(AUVTRACK_REPORT_ASSET_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report-assets/report.js
  ${CMAKE_CURRENT_SOURCE_DIR}/report-assets/report.css
  ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_report_assets.cmake)
if(AUVTRACK_CHART_DIR)
  list(APPEND AUVTRACK_REPORT_ASSET_DEPENDS ${AUVTRACK_CHART_DIR}/dist/uPlot.iife.min.js)
endif()
add_custom_command(OUTPUT ${AUVTRACK_REPORT_ASSETS_SOURCE}
  COMMAND ${CMAKE_COMMAND} -DPAGE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/report-assets
    -DCHART_DIR=${AUVTRACK_CHART_DIR} -DOUTPUT=${AUVTRACK_REPORT_ASSETS_SOURCE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_report_assets.cmake
  DEPENDS ${AUVTRACK_REPORT_ASSET_DEPENDS}
  COMMENT "Embedding report.html's scripts" VERBATIM)
# The commit of the checkout, for report provenance (cmake/build_info.cmake, src/core/build_info.h):
# checked at every build, the source rewritten only when it changes.
set(AUVTRACK_BUILD_INFO_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp)
add_custom_target(auvtrack_build_info ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
    -DOUTPUT=${AUVTRACK_BUILD_INFO_SOURCE} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${AUVTRACK_BUILD_INFO_SOURCE}
  COMMENT "Recording the build's commit" VERBATIM)
add_library(auvtrack_core STATIC ${AUVTRACK_CORE_SOURCES} ${AUVTRACK_SCENARIO_SOURCE}
  ${AUVTRACK_REPORT_ASSETS_SOURCE} ${AUVTRACK_BUILD_INFO_SOURCE})
add_dependencies(auvtrack_core auvtrack_build_info)
target_include_directories(auvtrack_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(auvtrack_core PRIVATE ${AUVTRACK_WARNINGS})
target_link_libraries(auvtrack_core PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
  fmt::fmt Threads::Threads PkgConfig::NETCDF ZLIB::ZLIB)
set_target_properties(auvtrack_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(AUVTRACK_WITH_TORCH)
  find_package(Torch REQUIRED)
  # The fused MASAC passes (src/rl/dense_mlp.cpp) call OpenBLAS's sgemm directly: the same
  # library LibTorch's BLAS alternative resolves to (scripts/install-deps.sh).
  set(BLA_VENDOR OpenBLAS)
  find_package(BLAS REQUIRED)
  file(GLOB AUVTRACK_RL_SOURCES CONFIGURE_DEPENDS src/rl/*.cpp)
  if(AUVTRACK_RL_SOURCES)
    add_library(auvtrack_rl STATIC ${AUVTRACK_RL_SOURCES})
    target_compile_options(auvtrack_rl PRIVATE ${AUVTRACK_WARNINGS} -Wno-pedantic)
    target_link_libraries(auvtrack_rl PUBLIC auvtrack_core ${TORCH_LIBRARIES} BLAS::BLAS)
    # torch headers are third-party: keep their warnings out of -Werror.
    target_include_directories(auvtrack_rl SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
    target_compile_definitions(auvtrack_rl PUBLIC AUVTRACK_HAVE_TORCH=1)
    set_target_properties(auvtrack_rl PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endif()

# MPI (libopenmpi-dev): the experiment launcher of src/cluster/ (docs/cluster.md), built when
# MPI is found unless AUVTRACK_WITH_MPI=OFF; without it `--launcher mpi` is refused.
find_package(MPI COMPONENTS CXX QUIET)
option(AUVTRACK_WITH_MPI "Build the MPI experiment launcher (src/cluster/, needs libopenmpi-dev)"
  ${MPI_CXX_FOUND})
if(AUVTRACK_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  add_library(auvtrack_mpi STATIC src/cluster/mpi_session.cpp)
  target_compile_options(auvtrack_mpi PRIVATE ${AUVTRACK_WARNINGS})
  target_link_libraries(auvtrack_mpi PUBLIC auvtrack_core PRIVATE MPI::MPI_CXX)
  target_compile_definitions(auvtrack_mpi PUBLIC AUVTRACK_HAVE_MPI=1)
  set_target_properties(auvtrack_mpi PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

file(GLOB AUVTRACK_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(auvtrack ${AUVTRACK_CLI_SOURCES})
target_compile_options(auvtrack PRIVATE ${AUVTRACK_WARNINGS})
target_link_libraries(auvtrack PRIVATE auvtrack_core CLI11::CLI11)
target_compile_definitions(auvtrack PRIVATE AUVTRACK_VERSION="${PROJECT_VERSION}")
if(TARGET auvtrack_rl)
  target_link_libraries(auvtrack PRIVATE auvtrack_rl)
endif()
if(TARGET auvtrack_mpi)
  target_link_libraries(auvtrack PRIVATE auvtrack_mpi)
endif()

if(AUVTRACK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB AUVTRACK_TEST_SOURCES CONFIGURE_DEPENDS
    tests/core/*_test.cpp tests/io/*_test.cpp tests/config/*_test.cpp tests/sim/*_test.cpp tests/env/*_test.cpp
    tests/control/*_test.cpp tests/eval/*_test.cpp tests/report/*_test.cpp)
  add_executable(auvtrack_tests ${AUVTRACK_TEST_SOURCES})
  target_compile_options(auvtrack_tests PRIVATE ${AUVTRACK_WARNINGS})
  target_link_libraries(auvtrack_tests PRIVATE auvtrack_core GTest::gtest_main)
  gtest_discover_tests(auvtrack_tests DISCOVERY_TIMEOUT 60)

  if(TARGET auvtrack_rl)
    file(GLOB AUVTRACK_RL_TEST_SOURCES CONFIGURE_DEPENDS tests/rl/*_test.cpp)
    if(AUVTRACK_RL_TEST_SOURCES)
      add_executable(auvtrack_rl_tests ${AUVTRACK_RL_TEST_SOURCES})
      target_compile_options(auvtrack_rl_tests PRIVATE ${AUVTRACK_WARNINGS} -Wno-pedantic)
      target_link_libraries(auvtrack_rl_tests PRIVATE auvtrack_rl GTest::gtest_main)
      gtest_discover_tests(auvtrack_rl_tests DISCOVERY_TIMEOUT 120)
    endif()
  endif()

  # The command-line tool is tested end to end through its real executable.
  file(GLOB AUVTRACK_CLI_TESTS CONFIGURE_DEPENDS tests/cli/*_test.sh)
  foreach(script ${AUVTRACK_CLI_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:auvtrack>)
  endforeach()
  # report.html in a real browser (Debian's chromium driven by playwright-core from the npm
  # install above); the test skips, saying why, where either is absent.
  add_test(NAME report.browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/report/browser/run.sh
    $<TARGET_FILE:auvtrack> ${AUVTRACK_REPORT_NPM_DIR} ${CMAKE_CURRENT_BINARY_DIR}/test-artifacts)
  set_tests_properties(report.browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()

if(AUVTRACK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB AUVTRACK_BENCH_SOURCES CONFIGURE_DEPENDS bench/*_bench.cpp)
  foreach(source ${AUVTRACK_BENCH_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    if(name MATCHES "^rl_" AND NOT TARGET auvtrack_rl)
      continue()
    endif()
    add_executable(${name} ${source})
    target_compile_options(${name} PRIVATE ${AUVTRACK_WARNINGS})
    target_link_libraries(${name} PRIVATE auvtrack_core benchmark::benchmark)
    if(name MATCHES "^rl_")
      target_link_libraries(${name} PRIVATE auvtrack_rl)
    endif()
  endforeach()
endif()

# ============================================================================================
# BEGIN Python bindings (python/; see python/README.md)
# The pybind11 module auvtrack._auvtrack and the pure-Python package `auvtrack`, assembled in
# <build>/python/auvtrack so that PYTHONPATH=<build>/python makes `import auvtrack` work.
# Built with Debian's /usr/bin/python3 (its numpy and pybind11), never a pyenv interpreter
# that happens to come first on PATH; pass -DPython3_EXECUTABLE=... to choose another.
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the bindings")
endif()
find_package(Python3 COMPONENTS Interpreter Development QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(AUVTRACK_PYTHON_DEFAULT ON)
else()
  set(AUVTRACK_PYTHON_DEFAULT OFF)
endif()
option(AUVTRACK_BUILD_PYTHON "Build the Python bindings (needs pybind11-dev and python3-dev)"
  ${AUVTRACK_PYTHON_DEFAULT})

if(AUVTRACK_BUILD_PYTHON)
  if(NOT (Python3_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "AUVTRACK_BUILD_PYTHON=ON needs Python 3 (Interpreter, Development) and "
      "pybind11 (apt install python3-dev pybind11-dev python3-numpy)")
  endif()
  set(AUVTRACK_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/python/auvtrack)

  # The .py files are copied next to the module at build time.
  file(GLOB AUVTRACK_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/auvtrack/*.py)
  set(AUVTRACK_PYTHON_COPIES)
  foreach(source ${AUVTRACK_PYTHON_FILES})
    get_filename_component(name ${source} NAME)
    add_custom_command(OUTPUT ${AUVTRACK_PYTHON_PACKAGE_DIR}/${name}
      COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${AUVTRACK_PYTHON_PACKAGE_DIR}/${name}
      DEPENDS ${source} VERBATIM)
    list(APPEND AUVTRACK_PYTHON_COPIES ${AUVTRACK_PYTHON_PACKAGE_DIR}/${name})
  endforeach()
  add_custom_target(auvtrack_python_files ALL DEPENDS ${AUVTRACK_PYTHON_COPIES})

  # pybind11's and Python's headers come through imported targets, i.e. as SYSTEM includes:
  # their warnings stay out of -Werror. NO_EXTRAS: no LTO (GCC 12's LTO link of this module
  # only adds false -Wstringop-overflow warnings and serial LTRANS time) and no strip.
  pybind11_add_module(_auvtrack MODULE NO_EXTRAS python/src/module.cpp)
  target_compile_options(_auvtrack PRIVATE ${AUVTRACK_WARNINGS})
  target_compile_definitions(_auvtrack PRIVATE AUVTRACK_VERSION="${PROJECT_VERSION}")
  if(TARGET auvtrack_rl)
    target_link_libraries(_auvtrack PRIVATE auvtrack_rl)  # load_policy
    target_compile_options(_auvtrack PRIVATE -Wno-pedantic)
  else()
    target_link_libraries(_auvtrack PRIVATE auvtrack_core)  # load_policy raises RuntimeError
  endif()
  # $<1:...> keeps multi-config generators from adding a per-config subdirectory.
  set_target_properties(_auvtrack PROPERTIES LIBRARY_OUTPUT_DIRECTORY
    "$<1:${AUVTRACK_PYTHON_PACKAGE_DIR}>")
  add_dependencies(_auvtrack auvtrack_python_files)

  # `cmake --install <build> --component python` puts the package into Python's site-packages
  # (or -DAUVTRACK_PYTHON_INSTALL_DIR=...).
  set(AUVTRACK_PYTHON_INSTALL_DIR "${Python3_SITEARCH}" CACHE PATH
    "Directory that receives the auvtrack Python package on install")
  install(TARGETS _auvtrack LIBRARY DESTINATION ${AUVTRACK_PYTHON_INSTALL_DIR}/auvtrack
    COMPONENT python)
  install(FILES ${AUVTRACK_PYTHON_FILES} DESTINATION ${AUVTRACK_PYTHON_INSTALL_DIR}/auvtrack
    COMPONENT python)

  if(AUVTRACK_BUILD_TESTS)
    add_test(NAME python.auvtrack
      COMMAND ${Python3_EXECUTABLE} -B -m unittest discover -v
        -s ${CMAKE_CURRENT_SOURCE_DIR}/tests/python -p "test_*.py"
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.auvtrack PROPERTIES TIMEOUT 900 ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}/python;AUVTRACK_BIN=$<TARGET_FILE:auvtrack>;PYTHONDONTWRITEBYTECODE=1")
  endif()
endif()
# END Python bindings
# ============================================================================================

if(AUVTRACK_FUZZ)
  add_subdirectory(fuzz)
endif()

# Under AUVTRACK_SANITIZE the Python interpreter (not built with ASan) loads an ASan-built module:
# the ASan runtime must be loaded first (LD_PRELOAD), with libstdc++ right after it, so that ASan's
# __cxa_throw interceptor finds the real function when it starts (the interpreter itself does not
# load libstdc++; without it the first C++ exception aborts: "CHECK failed: ...
# real___cxa_throw != 0"); CPython's own allocations that live to exit are not leaks of ours
# (detect_leaks=0 for this one test).
if(AUVTRACK_SANITIZE AND TEST python.auvtrack)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
    OUTPUT_VARIABLE AUVTRACK_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
    OUTPUT_VARIABLE AUVTRACK_LIBSTDCXX OUTPUT_STRIP_TRAILING_WHITESPACE)
  set_property(TEST python.auvtrack APPEND PROPERTY ENVIRONMENT
    "LD_PRELOAD=${AUVTRACK_LIBASAN}:${AUVTRACK_LIBSTDCXX}")
  set_property(TEST python.auvtrack APPEND PROPERTY ENVIRONMENT_MODIFICATION
    "ASAN_OPTIONS=string_append::detect_leaks=0")
endif()
