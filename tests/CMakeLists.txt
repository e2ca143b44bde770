# tests/ mirrors src/: one folder per responsibility, one shared support library (fixture,
# tolerances, image comparison, the standard warps).
find_package(GTest REQUIRED)
include(GoogleTest)

# PoCL compiles kernels at first use: its cache and ewa's program binaries, build-local, make
# later runs fast.
set(EWA_TEST_ENV "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl_cache"
                 "EWA_KERNEL_CACHE=${CMAKE_BINARY_DIR}/ewa_kernel_cache")

add_library(ewa_test_support STATIC support/test_util.cpp)
target_link_libraries(ewa_test_support PUBLIC ewa ewa_scenes opencv_imgcodecs GTest::gtest)
target_include_directories(ewa_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support
                                                   ${CMAKE_SOURCE_DIR}/src)

# ewa_test(folder/name): tests/folder/name.cpp, linked with the support library.
function(ewa_test path)
    get_filename_component(name ${path} NAME)
    add_executable(${name} ${path}.cpp)
    target_link_libraries(${name} PRIVATE ewa_test_support GTest::gtest_main)
    # Listing tests (at build time) touches no OpenCL: contexts are created inside tests.
    gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}" DISCOVERY_TIMEOUT 60)
endfunction()

ewa_test(api/errors_test)
ewa_test(geometry/geometry_test)
ewa_test(gather/gather_test)
ewa_test(gather/levels_test)
ewa_test(gather/properties_test)
ewa_test(gather/filters_test)
ewa_test(gather/colour_test)
ewa_test(gather/umat_test)
ewa_test(splat/splat_test)
ewa_test(splat/splat_properties_test)
ewa_test(runtime/threads_test)
ewa_test(runtime/reliability_test)
ewa_test(runtime/progress_test)
ewa_test(runtime/scratch_test)
ewa_test(homography/homography_test)
ewa_test(plan/warp_plan_test)

# Tests of the images' ways in and out again with device copies (EWA_HOST_BUFFERS=0): the
# path of a device that does not work in host memory (uploads, staged bands, read-backs).
function(ewa_device_copies_test name filter)
    add_test(NAME ${name}_device_copies COMMAND ${name} --gtest_filter=${filter})
    set_tests_properties(${name}_device_copies PROPERTIES ENVIRONMENT
                         "${EWA_TEST_ENV};EWA_HOST_BUFFERS=0")
endfunction()
ewa_device_copies_test(properties_test
    "*DstRoiAndInPlace:*TransparentFillsADestinationItAllocates:*PreparedSourceReusesItsPyramid")
ewa_device_copies_test(splat_properties_test
    "*BitIdenticalFromRunToRun:*TransparentLeavesUncoveredPixelsAlone:*ReferenceBackendAndRoisAndInPlace")
ewa_device_copies_test(warp_plan_test "*PerspectiveEqualsTheOneShotCallForEveryBorderAndFilter")
ewa_device_copies_test(reliability_test "*BandedGatherEqualsOneLaunch:*BandedSplatEqualsOneLaunch")
ewa_device_copies_test(levels_test "*WarpFromLevelEqualsTheWholeWarpWhereItWrites")

ewa_test(cli/cli_formats_test)
target_compile_definitions(cli_formats_test PRIVATE EWA_WARP_BINARY="$<TARGET_FILE:ewa-warp>")
add_dependencies(cli_formats_test ewa-warp)

# A video decoder and encoder that crash or hang, for video_test's helper-process cases.
add_library(ewa_test_video_crash MODULE cli/video_crash.cpp)
target_link_libraries(ewa_test_video_crash PRIVATE ${CMAKE_DL_LIBS})
ewa_test(cli/video_test)
target_compile_definitions(video_test PRIVATE EWA_WARP_BINARY="$<TARGET_FILE:ewa-warp>"
                                              EWA_VIDEO_CRASH="$<TARGET_FILE:ewa_test_video_crash>")
target_link_libraries(video_test PRIVATE opencv_videoio)
add_dependencies(video_test ewa-warp ewa_test_video_crash)

# A PNG decoder that crashes, for cli_test's helper-process case.
add_library(ewa_test_png_crash MODULE cli/png_crash.cpp)
add_test(NAME cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:ewa-warp>
                               $<TARGET_FILE:ewa_test_png_crash>)
set_tests_properties(cli_test PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}")
add_test(NAME batch_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/batch_test.sh $<TARGET_FILE:ewa-warp>)
set_tests_properties(batch_test PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}")

add_test(NAME binary_cache_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runtime/binary_cache_test.sh
                 $<TARGET_FILE:ewa-warp>)
set_tests_properties(binary_cache_test PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}")

# Every kernel helper has its C++ twin (src/geometry, src/reference) or is named kernel-only.
add_test(NAME geometry_twins
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/geometry/twins_test.sh ${CMAKE_SOURCE_DIR})

add_test(NAME install_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(install_test PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}")

add_subdirectory(fuzz)

# The C++ side of the Python tests (tests/python/, run by scripts/test.sh after ctest).
add_executable(ewa_py_oracle python/oracle.cpp)
target_link_libraries(ewa_py_oracle PRIVATE ewa)
