# Benchmarks, run on demand (not part of the test suite). Enable from the top level with
#   option(AEROGRASP_BUILD_BENCHMARKS "Build the benchmarks in tools/" OFF)
#   if(AEROGRASP_BUILD_BENCHMARKS)
#       add_subdirectory(tools)
#   endif()
# then: cmake --build <dir> --target bench_transfer && <dir>/tools/bench_transfer
add_executable(bench_transfer bench_transfer.cpp)
target_link_libraries(bench_transfer PRIVATE aerograsp::aerograsp)
set_target_properties(bench_transfer PROPERTIES CXX_EXTENSIONS OFF)
if(COMMAND aerograsp_set_warnings)
    aerograsp_set_warnings(bench_transfer)
endif()

add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE aerograsp::aerograsp)
set_target_properties(bench_planner PROPERTIES CXX_EXTENSIONS OFF)
if(COMMAND aerograsp_set_warnings)
    aerograsp_set_warnings(bench_planner)
endif()
