find_package(GTest REQUIRED)
include(GoogleTest)

# PoCL compiles kernels at first use; a build-local cache makes later runs fast.
set(EWA_TEST_ENV "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl_cache")

add_library(ewa_test_util STATIC test_util.cpp)
target_link_libraries(ewa_test_util PUBLIC ewa ewa_scenes GTest::gtest)

function(ewa_test name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE ewa_test_util GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
    # Listing tests (at build time) touches no OpenCL: contexts are created inside tests.
    gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}" DISCOVERY_TIMEOUT 60)
endfunction()

ewa_test(gather_test)
ewa_test(properties_test)
ewa_test(errors_test)
ewa_test(homography_test)
ewa_test(threads_test)
ewa_test(splat_test)
ewa_test(splat_properties_test)
ewa_test(reliability_test)
ewa_test(filters_test)
ewa_test(colour_test)

add_test(NAME cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:ewa-warp>)
set_tests_properties(cli_test PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}")

ewa_test(cli_formats_test)
target_compile_definitions(cli_formats_test PRIVATE EWA_WARP_BINARY="$<TARGET_FILE:ewa-warp>")
add_dependencies(cli_formats_test ewa-warp)

add_test(NAME install_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_test PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}")

ewa_test(umat_test)

add_subdirectory(fuzz)
