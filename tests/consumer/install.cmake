# ctest fixture consumer.install: a clean install of the built tree into a scratch prefix.
#   cmake -D BUILD_DIR=... -D PREFIX=... -D CONSUMER_BUILD_DIR=... [-D CONFIG=...] -P install.cmake
foreach(var BUILD_DIR PREFIX CONSUMER_BUILD_DIR)
    if(NOT DEFINED ${var})
        message(FATAL_ERROR "install.cmake: ${var} not set")
    endif()
endforeach()

# Nothing stale may satisfy the consumer: start from an empty prefix and build directory.
file(REMOVE_RECURSE "${PREFIX}" "${CONSUMER_BUILD_DIR}")

set(config_args "")
if(CONFIG)
    set(config_args --config "${CONFIG}")
endif()
execute_process(
    COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}" ${config_args}
    RESULT_VARIABLE result)
if(NOT result EQUAL 0)
    message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed: ${result}")
endif()

file(GLOB_RECURSE config_files "${PREFIX}/*/aerograspConfig.cmake")
if(NOT config_files)
    message(FATAL_ERROR "no aerograspConfig.cmake installed under ${PREFIX}")
endif()
message(STATUS "installed aerograsp into ${PREFIX}: ${config_files}")
