# The Python package erts (docs/python.md): the compiled module erts._erts (pybind11) binding the
# C++ libraries, and the pure-Python layer python/erts/*.py, both laid out in
# <build>/python/erts/ so that `PYTHONPATH=<build>/python python3 -c "import erts"` works from
# the build tree. Included by the top-level CMakeLists.txt when ERTS_PYTHON is on.
set(ERTS_PYTHON_DIR "${CMAKE_BINARY_DIR}/python")

# NO_EXTRAS: no link-time optimisation or stripping (the libraries are plain objects anyway).
pybind11_add_module(_erts MODULE NO_EXTRAS erts_module.cpp)
target_link_libraries(_erts PRIVATE erts_study)
set_target_properties(_erts PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${ERTS_PYTHON_DIR}/erts")

# The pure-Python files, copied next to the module whenever they change.
file(GLOB _erts_py CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/erts/*.py")
set(_erts_py_out)
foreach(f ${_erts_py})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT "${ERTS_PYTHON_DIR}/erts/${n}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${f}" "${ERTS_PYTHON_DIR}/erts/${n}"
    DEPENDS "${f}" COMMENT "Python: erts/${n}")
  list(APPEND _erts_py_out "${ERTS_PYTHON_DIR}/erts/${n}")
endforeach()
# `cmake --build build --target erts_python`: the importable package (module and .py files).
add_custom_target(erts_python ALL DEPENDS _erts ${_erts_py_out})

# `cmake --install build --component python --prefix VENV` (or any prefix): the package into
# VENV/lib/python3.X/site-packages/erts, which that virtualenv's interpreter then imports.
set(ERTS_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where `cmake --install --component python` puts the package, under the prefix")
install(TARGETS _erts LIBRARY DESTINATION "${ERTS_PYTHON_INSTALL_DIR}/erts" COMPONENT python)
install(FILES ${_erts_py} DESTINATION "${ERTS_PYTHON_INSTALL_DIR}/erts" COMPONENT python)

# python/tests (pytest, label unit): the module from the build tree, the erts binary for the
# study test, the Gymnasium recordings of tests/data. -p no:cacheprovider: nothing is written
# into the source tree.
add_test(NAME python.pytest
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(python.pytest PROPERTIES LABELS unit TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${ERTS_PYTHON_DIR};ERTS_BINARY=$<TARGET_FILE:erts>;ERTS_TESTDATA_DIR=${CMAKE_SOURCE_DIR}/tests/data")
