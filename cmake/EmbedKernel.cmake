# Turns one OpenCL C file into a C++ source that defines
#   extern const char* const <NAME>;
# Run as a script:  cmake -DIN=... -DOUT=... -DNAME=... -P EmbedKernel.cmake
# The kernels' shared headers are inlined here (their #include lines replaced by
# their text), so the program source is self-contained and needs no search path.
file(READ "${IN}" body)
get_filename_component(dir "${IN}" DIRECTORY)
string(REGEX MATCHALL "#include \"[^\"]+\"" includes "${body}")
foreach(inc IN LISTS includes)
    string(REGEX REPLACE "#include \"([^\"]+)\"" "\\1" header "${inc}")
    file(READ "${dir}/${header}" header_text)
    string(REPLACE "${inc}" "${header_text}" body "${body}")
endforeach()
# Raw string literal with a delimiter that cannot occur in OpenCL C.
file(WRITE "${OUT}" "// Generated from ${IN} by cmake/EmbedKernel.cmake; do not edit.\n"
    "extern const char* const ${NAME};\n"
    "const char* const ${NAME} = R\"ewa_cl(${body})ewa_cl\";\n")
