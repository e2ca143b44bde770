# The Python extension ewa._ewa (nanobind), installed beside the ewa/ package by
# `pip install .` (pyproject.toml, scikit-build-core), with its .pyi stubs.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_ewa NB_STATIC module.cpp arrays.cpp convert.cpp errors.cpp levels.cpp
                    params.cpp plan.cpp)
target_link_libraries(_ewa PRIVATE ewa)
target_compile_options(_ewa PRIVATE -Wall -Wextra)
install(TARGETS _ewa LIBRARY DESTINATION ewa COMPONENT python)

# Stubs from the built module, so editors complete and check calls.
nanobind_add_stub(_ewa_stub MODULE _ewa OUTPUT _ewa.pyi PYTHON_PATH $<TARGET_FILE_DIR:_ewa>
                  DEPENDS _ewa)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_ewa.pyi DESTINATION ewa COMPONENT python)
