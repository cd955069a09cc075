# aerograsp: minimum-time aerial grasping of a moving target (Spica et al.).
#
#   cmake -S . -B build -G Ninja && cmake --build build -j2 && ctest --test-dir build
#
# Targets: aerograsp (C++17 library, alias aerograsp::aerograsp, installed with a CMake
# package config), aerograsp_tests (Catch2), _core (pybind11 extension of the Python package,
# built when AEROGRASP_BUILD_PYTHON is ON, which scikit-build-core turns on).
# The policies of every CMake version in the range are set to NEW.
cmake_minimum_required(VERSION 3.18...4.5)

project(aerograsp VERSION 0.1.0
        DESCRIPTION "Aerial grasping of a moving target with a quadrotor UAV"
        LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
    set(_aerograsp_top_level ON)
else()
    set(_aerograsp_top_level OFF)
endif()
# scikit-build-core defines SKBUILD when it drives the build (pip install .).
if(DEFINED SKBUILD)
    set(_aerograsp_skbuild ON)
else()
    set(_aerograsp_skbuild OFF)
endif()
if(_aerograsp_top_level AND NOT _aerograsp_skbuild)
    set(_aerograsp_tests_default ON)
else()
    set(_aerograsp_tests_default OFF)
endif()

option(AEROGRASP_BUILD_TESTS "Build the C++ tests and register them with ctest" ${_aerograsp_tests_default})
option(AEROGRASP_BUILD_PYTHON "Build the pybind11 extension aerograsp._core" ${_aerograsp_skbuild})
option(AEROGRASP_WERROR "Treat compiler warnings in aerograsp's own code as errors" OFF)
# A wheel carries only the Python package, not the C++ headers and CMake package.
if(_aerograsp_skbuild)
    set(_aerograsp_install_default OFF)
else()
    set(_aerograsp_install_default ${_aerograsp_top_level})
endif()
option(AEROGRASP_INSTALL "Install the C++ library, headers and CMake package" ${_aerograsp_install_default})

get_property(_aerograsp_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(_aerograsp_top_level AND NOT _aerograsp_multi_config AND NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# --- dependencies: Eigen3::Eigen, aerograsp::nlopt, Boost::headers -------------------------
include(cmake/aerograspDependencies.cmake)
if(NOT AEROGRASP_DEPENDENCIES_FOUND)
    message(FATAL_ERROR "aerograsp: ${AEROGRASP_DEPENDENCIES_MESSAGE}\nRun tools/setup.sh to install them.")
endif()
message(STATUS "aerograsp: NLopt target ${AEROGRASP_NLOPT_TARGET}")

# Warnings for our own targets only; third-party headers come in through imported targets,
# whose include directories are SYSTEM, so their warnings do not count.
function(aerograsp_set_warnings target)
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
        target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
        if(AEROGRASP_WERROR)
            target_compile_options(${target} PRIVATE -Werror)
        endif()
    elseif(MSVC)
        target_compile_options(${target} PRIVATE /W4 $<$<BOOL:${AEROGRASP_WERROR}>:/WX>)
    endif()
endfunction()

# --- the library --------------------------------------------------------------------------
# Sources are grouped by layer (src/model, src/maneuvers, src/transfer, src/planning,
# src/simulation, src/replanning); src/python holds the bindings, built separately below.
file(GLOB AEROGRASP_SOURCES CONFIGURE_DEPENDS
    "${PROJECT_SOURCE_DIR}/src/*.cpp" "${PROJECT_SOURCE_DIR}/src/model/*.cpp"
    "${PROJECT_SOURCE_DIR}/src/maneuvers/*.cpp" "${PROJECT_SOURCE_DIR}/src/transfer/*.cpp"
    "${PROJECT_SOURCE_DIR}/src/planning/*.cpp" "${PROJECT_SOURCE_DIR}/src/simulation/*.cpp"
    "${PROJECT_SOURCE_DIR}/src/replanning/*.cpp")
add_library(aerograsp ${AEROGRASP_SOURCES})
add_library(aerograsp::aerograsp ALIAS aerograsp)
target_include_directories(aerograsp PUBLIC
    "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
    "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
# The layers' private headers (src/<layer>/*.hpp) are included as "<layer>/<name>.hpp".
target_include_directories(aerograsp PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_compile_features(aerograsp PUBLIC cxx_std_17)
set_target_properties(aerograsp PROPERTIES
    CXX_EXTENSIONS OFF
    POSITION_INDEPENDENT_CODE ON  # linked into the Python extension module
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    EXPORT_NAME aerograsp)
target_link_libraries(aerograsp
    PUBLIC Eigen3::Eigen
    PRIVATE aerograsp::nlopt Boost::headers)
aerograsp_set_warnings(aerograsp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    # The library never reads errno; without this, every sqrt of the rotor-speed checks
    # keeps a branch to libm for setting it, and no sqrt is vectorized.
    target_compile_options(aerograsp PRIVATE -fno-math-errno)
endif()

# --- install and CMake package -------------------------------------------------------------
if(AEROGRASP_INSTALL)
    set(AEROGRASP_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/aerograsp")
    install(TARGETS aerograsp EXPORT aerograspTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(DIRECTORY include/aerograsp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
            FILES_MATCHING PATTERN "*.hpp")
    install(EXPORT aerograspTargets NAMESPACE aerograsp:: DESTINATION ${AEROGRASP_CMAKE_DIR})
    configure_package_config_file(cmake/aerograspConfig.cmake.in
        "${PROJECT_BINARY_DIR}/aerograspConfig.cmake"
        INSTALL_DESTINATION ${AEROGRASP_CMAKE_DIR})
    write_basic_package_version_file("${PROJECT_BINARY_DIR}/aerograspConfigVersion.cmake"
        VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
    install(FILES
        "${PROJECT_BINARY_DIR}/aerograspConfig.cmake"
        "${PROJECT_BINARY_DIR}/aerograspConfigVersion.cmake"
        cmake/aerograspDependencies.cmake
        DESTINATION ${AEROGRASP_CMAKE_DIR})
endif()

# --- C++ tests ----------------------------------------------------------------------------
if(AEROGRASP_BUILD_TESTS)
    enable_testing()
    find_package(Catch2 2 CONFIG REQUIRED)
    include(Catch)

    # One folder per layer of src/ (model, maneuvers, transfer, ...); the shared helpers stay in tests/cpp.
    file(GLOB_RECURSE AEROGRASP_TEST_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/cpp/test_*.cpp")
    add_executable(aerograsp_tests tests/cpp/main.cpp ${AEROGRASP_TEST_SOURCES})
    target_link_libraries(aerograsp_tests PRIVATE aerograsp::aerograsp aerograsp::nlopt
                          Boost::headers Catch2::Catch2)
    # The library's private headers too: a few tests check internals against the public API.
    target_include_directories(aerograsp_tests PRIVATE "${PROJECT_SOURCE_DIR}/src" "${PROJECT_SOURCE_DIR}/tests/cpp")
    set_target_properties(aerograsp_tests PROPERTIES CXX_EXTENSIONS OFF)
    aerograsp_set_warnings(aerograsp_tests)
    # --warn NoTests: an entry whose name matches no test case fails instead of passing
    # with "No tests ran" (a ';' in a name once split one test case into two such entries).
    catch_discover_tests(aerograsp_tests EXTRA_ARGS --warn NoTests)
    # The suite checks its own registration: every entry of aerograsp_tests runs exactly
    # the test case it is named after, and every test case has an entry.
    add_test(NAME ctest.every_entry_runs_a_test_case
        COMMAND "${CMAKE_COMMAND}"
            -D "CTEST_COMMAND=${CMAKE_CTEST_COMMAND}"
            -D "BUILD_DIR=${PROJECT_BINARY_DIR}"
            -D "TEST_EXECUTABLE=$<TARGET_FILE:aerograsp_tests>"
            -P "${PROJECT_SOURCE_DIR}/tests/cpp/check_discovery.cmake")

    # The numbered C++ example is built and run with the tests so that it cannot rot.
    add_executable(example_01_plan examples/01_plan.cpp)
    target_link_libraries(example_01_plan PRIVATE aerograsp::aerograsp)
    set_target_properties(example_01_plan PROPERTIES CXX_EXTENSIONS OFF)
    aerograsp_set_warnings(example_01_plan)
    add_test(NAME example.01_plan COMMAND example_01_plan)
    set_tests_properties(example.01_plan PROPERTIES PASS_REGULAR_EXPRESSION "grasp succeeded")

    # The installed package must be usable from another CMake project: install into a
    # scratch prefix, then configure, build and run tests/consumer against that prefix only.
    if(AEROGRASP_INSTALL)
        set(_consumer_prefix "${PROJECT_BINARY_DIR}/consumer-test/prefix")
        set(_consumer_build "${PROJECT_BINARY_DIR}/consumer-test/build")
        add_test(NAME consumer.install
            COMMAND "${CMAKE_COMMAND}"
                -D "BUILD_DIR=${PROJECT_BINARY_DIR}"
                -D "PREFIX=${_consumer_prefix}"
                -D "CONSUMER_BUILD_DIR=${_consumer_build}"
                -D "CONFIG=$<CONFIG>"
                -P "${PROJECT_SOURCE_DIR}/tests/consumer/install.cmake")
        set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP aerograsp_installed)
        add_test(NAME consumer.build_and_run
            COMMAND "${CMAKE_CTEST_COMMAND}"
                --build-and-test "${PROJECT_SOURCE_DIR}/tests/consumer" "${_consumer_build}"
                --build-generator "${CMAKE_GENERATOR}"
                --build-config "$<CONFIG>"
                --build-options
                    "-DCMAKE_PREFIX_PATH=${_consumer_prefix}"
                    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
                    "-DCMAKE_BUILD_TYPE=$<CONFIG>"
                    "-DAEROGRASP_EXPECTED_PREFIX=${_consumer_prefix}"
                    "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF"
                --test-command aerograsp_consumer)
        set_tests_properties(consumer.build_and_run PROPERTIES FIXTURES_REQUIRED aerograsp_installed)
    endif()
endif()

# --- Python extension module aerograsp._core -----------------------------------------------
if(AEROGRASP_BUILD_PYTHON)
    find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
    if(NOT pybind11_DIR)
        # A plain cmake run (not scikit-build-core): ask the pip-installed pybind11.
        execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                        OUTPUT_VARIABLE _aerograsp_pybind11_dir
                        OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    endif()
    find_package(pybind11 2.11 CONFIG REQUIRED HINTS "${_aerograsp_pybind11_dir}")
    file(GLOB AEROGRASP_PYTHON_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/python/*.cpp")
    pybind11_add_module(_core MODULE ${AEROGRASP_PYTHON_SOURCES})
    target_link_libraries(_core PRIVATE aerograsp::aerograsp)
    target_compile_definitions(_core PRIVATE AEROGRASP_VERSION="${PROJECT_VERSION}")
    set_target_properties(_core PROPERTIES CXX_EXTENSIONS OFF)
    aerograsp_set_warnings(_core)
    if(_aerograsp_skbuild)
        # Relative to the wheel's platlib root: next to python/aerograsp/__init__.py.
        set(_aerograsp_py_default_dir aerograsp)
    else()
        set(_aerograsp_py_default_dir
            "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages/aerograsp")
    endif()
    set(AEROGRASP_PYTHON_INSTALL_DIR "${_aerograsp_py_default_dir}" CACHE STRING
        "Where to install the extension module _core (relative to the install prefix)")
    install(TARGETS _core LIBRARY DESTINATION "${AEROGRASP_PYTHON_INSTALL_DIR}" COMPONENT python)
endif()

# Benchmarks (tools/bench_*.cpp): run on demand, never part of the test suite.
option(AEROGRASP_BUILD_BENCHMARKS "Build the benchmarks in tools/" OFF)
if(AEROGRASP_BUILD_BENCHMARKS)
    add_subdirectory(tools)
endif()
