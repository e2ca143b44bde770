# Turns one OpenCL C file into a C++ source that defines
#   extern const char* const <NAME>;
# Run as a script:  cmake -DIN=... -DOUT=... -DNAME=... -P EmbedKernel.cmake
# Local #include "..." lines are replaced by the file's text, recursively (headers carry
# include guards), so the program source is self-contained and needs no search path.
file(READ "${IN}" body)
get_filename_component(dir "${IN}" DIRECTORY)
foreach(depth RANGE 8)
    string(REGEX MATCH "#include \"[^\"]+\"" inc "${body}")
    if(NOT inc)
        break()
    endif()
    string(REGEX REPLACE "#include \"([^\"]+)\"" "\\1" header "${inc}")
    file(READ "${dir}/${header}" header_text)
    string(REPLACE "${inc}" "${header_text}" body "${body}")
endforeach()
if(inc)
    message(FATAL_ERROR "${IN}: includes nested too deeply")
endif()
# Raw string literal with a delimiter that cannot occur in OpenCL C.
file(WRITE "${OUT}" "// Generated from ${IN} by cmake/EmbedKernel.cmake; do not edit.\n"
    "extern const char* const ${NAME};\n"
    "const char* const ${NAME} = R\"ewa_cl(${body})ewa_cl\";\n")
