# A separate CMake project that uses an installed aerograsp exactly as a user would.
# Registered with ctest by the top-level CMakeLists.txt (consumer.build_and_run), which
# points CMAKE_PREFIX_PATH at a scratch install and sets AEROGRASP_EXPECTED_PREFIX to it.
cmake_minimum_required(VERSION 3.18...4.5)
project(aerograsp_consumer LANGUAGES CXX)

find_package(aerograsp 0.1 CONFIG REQUIRED)

if(AEROGRASP_EXPECTED_PREFIX)
    # The package and its headers must come from the install, not from the source tree.
    get_filename_component(expected "${AEROGRASP_EXPECTED_PREFIX}" REALPATH)
    get_filename_component(found "${aerograsp_DIR}" REALPATH)
    string(FIND "${found}/" "${expected}/" position)
    if(NOT position EQUAL 0)
        message(FATAL_ERROR "aerograsp found in ${found}, not under ${expected}")
    endif()
    get_target_property(includes aerograsp::aerograsp INTERFACE_INCLUDE_DIRECTORIES)
    foreach(dir IN LISTS includes)
        get_filename_component(dir "${dir}" REALPATH)
        string(FIND "${dir}/" "${expected}/" position)
        if(NOT position EQUAL 0)
            message(FATAL_ERROR "aerograsp::aerograsp includes ${dir}, outside ${expected}")
        endif()
    endforeach()
endif()

add_executable(aerograsp_consumer main.cpp)
target_link_libraries(aerograsp_consumer PRIVATE aerograsp::aerograsp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(aerograsp_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
endif()
