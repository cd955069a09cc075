// Entry point of the aerograsp_tests executable: Catch2 (v2) supplies main().
// The test cases live in tests/cpp/test_*.cpp.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
