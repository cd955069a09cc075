# Benchmarks, run on demand (never part of the test suite): the top level adds this folder
# with -DAEROGRASP_BUILD_BENCHMARKS=ON; tools/benchmark.py builds and runs them.
#   cmake --build <dir> --target bench_transfer && <dir>/tools/bench_transfer
# Sources in bench/; the executables stay in <dir>/tools/, where the docs run them.
foreach(benchmark bench_transfer bench_planner bench_replan bench_envelope bench_plan_time lag_check)
    add_executable(${benchmark} bench/${benchmark}.cpp)
    target_link_libraries(${benchmark} PRIVATE aerograsp::aerograsp)
    set_target_properties(${benchmark} PROPERTIES CXX_EXTENSIONS OFF)
    if(COMMAND aerograsp_set_warnings)
        aerograsp_set_warnings(${benchmark})
    endif()
endforeach()

# The stress target of Algorithm 2 against the tests' independent checker (run on demand):
#   cmake --build <dir> --target stress_transfer && <dir>/tools/stress_transfer 100000
add_executable(stress_transfer bench/stress_transfer.cpp)
target_include_directories(stress_transfer PRIVATE "${PROJECT_SOURCE_DIR}/tests/cpp")
target_link_libraries(stress_transfer PRIVATE aerograsp::aerograsp)
set_target_properties(stress_transfer PROPERTIES CXX_EXTENSIONS OFF)
if(COMMAND aerograsp_set_warnings)
    aerograsp_set_warnings(stress_transfer)
endif()
