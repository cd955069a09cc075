# Benchmarks, run on demand (never part of the test suite): the top level adds this folder
# with -DAEROGRASP_BUILD_BENCHMARKS=ON; tools/benchmark.py builds and runs them.
#   cmake --build <dir> --target bench_transfer && <dir>/tools/bench_transfer
foreach(benchmark bench_transfer bench_planner bench_replan bench_envelope)
    add_executable(${benchmark} ${benchmark}.cpp)
    target_link_libraries(${benchmark} PRIVATE aerograsp::aerograsp)
    set_target_properties(${benchmark} PROPERTIES CXX_EXTENSIONS OFF)
    if(COMMAND aerograsp_set_warnings)
        aerograsp_set_warnings(${benchmark})
    endif()
endforeach()
