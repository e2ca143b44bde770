cmake_minimum_required(VERSION 3.18)
project(ewa VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EWA_BUILD_TESTS "Build the tests" ON)
option(EWA_BUILD_BENCH "Build the benchmarks" ON)
option(EWA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EWA_FUZZ "Build the libFuzzer targets (clang; implies ASan and UBSan)" OFF)
option(EWA_PYTHON "Build the Python module (pip install . turns it on)" OFF)
if(EWA_PYTHON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # libewa is linked into the extension
endif()

find_package(OpenCL REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

if(EWA_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "EWA_FUZZ needs clang (e.g. CXX=clang++-14)")
    endif()
    # Coverage instrumentation for libFuzzer everywhere; the fuzz targets link -fsanitize=fuzzer.
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                        -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
elseif(EWA_SANITIZE)
    # UB is an error (a failed test), not a warning in the log.
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()

# Kernel sources embedded as C++ strings; editing a .cl (or the shared header) rebuilds.
set(EWA_KERNELS gather pyramid splat)
set(EWA_KERNEL_SOURCES)
foreach(k IN LISTS EWA_KERNELS)
    set(out "${CMAKE_CURRENT_BINARY_DIR}/kernels/${k}_cl.cpp")
    add_custom_command(
        OUTPUT "${out}"
        COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/kernels/${k}.cl
                -DOUT=${out} -DNAME=ewa_kernel_${k} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedKernel.cmake
        DEPENDS kernels/${k}.cl kernels/common.cl kernels/ewa_shared.h cmake/EmbedKernel.cmake
        COMMENT "Embedding kernels/${k}.cl")
    list(APPEND EWA_KERNEL_SOURCES "${out}")
endforeach()

# src/ by responsibility: runtime (OpenCL context, program cache, build options), geometry
# (the ellipse maths, twin of kernels/common.cl), api (argument checks), gather and splat
# (entry points, plans, launchers), reference (the CPU oracle), homography (fitting).
add_library(ewa
    src/api/validate.cpp
    src/gather/colour.cpp
    src/gather/filters.cpp
    src/gather/gather.cpp
    src/gather/gather_cl.cpp
    src/gather/gather_plan.cpp
    src/gather/levels.cpp
    src/gather/pyramid.cpp
    src/gather/source.cpp
    src/geometry/geometry.cpp
    src/homography/homography.cpp
    src/plan/warp_plan.cpp
    src/reference/gather_reference.cpp
    src/reference/splat_reference.cpp
    src/runtime/binary_cache.cpp
    src/runtime/build_options.cpp
    src/runtime/cl_runtime.cpp
    src/runtime/scratch.cpp
    src/splat/splat.cpp
    src/splat/splat_cl.cpp
    src/splat/splat_plan.cpp
    ${EWA_KERNEL_SOURCES})
add_library(ewa::ewa ALIAS ewa)
target_include_directories(ewa PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
target_include_directories(ewa PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The library needs no image files: its users (the Python module among them) do not load
# imgcodecs and the ~120 libraries Debian's build of it brings.
target_link_libraries(ewa PUBLIC opencv_core opencv_imgproc opencv_calib3d PRIVATE OpenCL::OpenCL)
target_compile_options(ewa PRIVATE -Wall -Wextra -Wpedantic)

# Procedural scenes for the demo, tests and benchmarks (not part of the installed library).
add_library(ewa_scenes STATIC src/scenes/scenes.cpp)
target_link_libraries(ewa_scenes PUBLIC opencv_core opencv_imgproc)
target_include_directories(ewa_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/scenes)

# The CLI's option parsing, image and video files and modules, also linked by the fuzz targets.
add_library(ewa_cli_options STATIC src/cli/options.cpp src/cli/image_io.cpp src/cli/modules.cpp
                                   src/cli/codecs_helper.cpp src/cli/video_io.cpp)
target_link_libraries(ewa_cli_options PUBLIC ewa ${CMAKE_DL_LIBS})
target_include_directories(ewa_cli_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
target_compile_options(ewa_cli_options PRIVATE -Wall -Wextra -Wpedantic)
# Where an installed ewa-warp finds its modules, from its own folder; the build tree's
# programs (tests, fuzz targets) find them in the build folder.
include(GNUInstallDirs)
file(RELATIVE_PATH EWA_MODULES_FROM_BIN "/prefix/${CMAKE_INSTALL_BINDIR}"
     "/prefix/${CMAKE_INSTALL_LIBDIR}/ewa")
target_compile_definitions(ewa_cli_options PRIVATE EWA_MODULES_FROM_BIN="${EWA_MODULES_FROM_BIN}"
                                                   EWA_MODULES_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(ewa_cli_options ewa_imgcodecs ewa_videoio)

# The tool's whole run (runTool), for its executable and the command-line fuzz target.
add_library(ewa_cli_tool STATIC src/cli/tool.cpp src/cli/demo.cpp src/cli/batch.cpp
                         src/cli/progress.cpp src/cli/warp_setup.cpp src/cli/video.cpp)
target_link_libraries(ewa_cli_tool PUBLIC ewa ewa_cli_options ewa_scenes)

# OpenCV's imgcodecs, in a module the tool loads at its first image (src/cli/codecs_module.cpp).
add_library(ewa_imgcodecs MODULE src/cli/codecs_module.cpp)
target_link_libraries(ewa_imgcodecs PRIVATE opencv_imgcodecs opencv_core)
target_compile_options(ewa_imgcodecs PRIVATE -Wall -Wextra -Wpedantic)

# OpenCV's videoio, in a module the tool loads only for videos (src/cli/video_io.hpp); OpenCV's
# package defines a target for every module it has.
if(NOT TARGET opencv_videoio)
    message(FATAL_ERROR "OpenCV's videoio module is missing (libopencv-videoio-dev)")
endif()
add_library(ewa_videoio MODULE src/cli/video_module.cpp)
target_include_directories(ewa_videoio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
target_link_libraries(ewa_videoio PRIVATE opencv_videoio opencv_core)
target_compile_options(ewa_videoio PRIVATE -Wall -Wextra -Wpedantic)
target_compile_options(ewa_cli_tool PRIVATE -Wall -Wextra -Wpedantic)

add_executable(ewa-warp src/cli/main.cpp)
target_link_libraries(ewa-warp PRIVATE ewa_cli_tool)
target_compile_options(ewa-warp PRIVATE -Wall -Wextra -Wpedantic)

install(TARGETS ewa ewa-warp EXPORT ewaTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ewa_imgcodecs ewa_videoio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/ewa)
install(DIRECTORY include/ewa DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ewaTargets NAMESPACE ewa:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ewa)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/ewaConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/ewaConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ewa)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ewaConfig.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ewa)

if(EWA_PYTHON)
    add_subdirectory(src/python)
endif()
if(EWA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(EWA_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
endif()
