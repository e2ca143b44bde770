# Fuzz targets (docs/reliability.md). Every build replays the committed corpus and the
# regression inputs through each target (ctest *_regressions, any compiler); with
# -DEWA_FUZZ=ON (clang) the libFuzzer executables are built too (scripts/fuzz.sh runs them).
set(EWA_FUZZ_TARGETS fuzz_points fuzz_matrix fuzz_api fuzz_image fuzz_cli)
foreach(target IN LISTS EWA_FUZZ_TARGETS)
    add_executable(${target}_replay ${target}.cpp replay_main.cpp)
    target_link_libraries(${target}_replay PRIVATE ewa ewa_cli_tool opencv_imgcodecs)
    target_include_directories(${target}_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    add_test(NAME ${target}_regressions
             COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    set_tests_properties(${target}_regressions PROPERTIES ENVIRONMENT "${EWA_TEST_ENV}")
    if(EWA_FUZZ)
        add_executable(${target} ${target}.cpp)
        target_link_libraries(${target} PRIVATE ewa ewa_cli_tool opencv_imgcodecs)
        target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
        target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    endif()
endforeach()
