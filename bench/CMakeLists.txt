find_package(benchmark REQUIRED)

add_executable(ewa_quality quality.cpp)
target_link_libraries(ewa_quality PRIVATE ewa ewa_scenes opencv_imgcodecs)

add_executable(ewa_gather_bench gather_bench.cpp)
target_link_libraries(ewa_gather_bench PRIVATE ewa ewa_scenes benchmark::benchmark)

add_executable(ewa_splat_bench splat_bench.cpp)
target_link_libraries(ewa_splat_bench PRIVATE ewa ewa_scenes benchmark::benchmark)

# The codecs module's load, read and write alone (bench/run_many.sh): no OpenCL, no imgcodecs
# linked.
add_executable(ewa_codecs_floor codecs_floor.cpp)
target_link_libraries(ewa_codecs_floor PRIVATE ewa_cli_options)
