# The Python module `sphmap` (pybind11): NumPy float32 arrays in and out, libsphmap.so underneath.
# Built for Debian's interpreter, the one python3-numpy, python3-pytest and pybind11-dev serve (a
# python3 earlier on PATH, such as a pyenv one, would lack NumPy); SPHMAP_PYTHON picks another.
if(EXISTS /usr/bin/python3)
  set(SPHMAP_PYTHON_DEFAULT /usr/bin/python3)
endif()
set(SPHMAP_PYTHON "${SPHMAP_PYTHON_DEFAULT}" CACHE FILEPATH "The Python interpreter the module is built for")
if(NOT SPHMAP_PYTHON)
  message(FATAL_ERROR "SPHMAP_BUILD_PYTHON: no /usr/bin/python3; give -DSPHMAP_PYTHON=/path/to/python3 or -DSPHMAP_BUILD_PYTHON=OFF")
endif()
set(Python_EXECUTABLE ${SPHMAP_PYTHON})
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "SPHMAP_BUILD_PYTHON needs ${SPHMAP_PYTHON} with its headers and pybind11 "
                      "(Debian: apt-get install python3-dev pybind11-dev python3-numpy python3-pytest; "
                      "scripts/install-deps.sh), or -DSPHMAP_BUILD_PYTHON=OFF")
endif()
set(SPHMAP_PYTHON_NEEDS numpy)
if(SPHMAP_BUILD_TESTS)
  list(APPEND SPHMAP_PYTHON_NEEDS pytest)
endif()
foreach(mod ${SPHMAP_PYTHON_NEEDS})
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import ${mod}" RESULT_VARIABLE missing OUTPUT_QUIET ERROR_QUIET)
  if(missing)
    message(FATAL_ERROR "${Python_EXECUTABLE} cannot import ${mod} (Debian: apt-get install python3-${mod}; "
                        "scripts/install-deps.sh), or -DSPHMAP_BUILD_PYTHON=OFF")
  endif()
endforeach()

# Debian's layout under a prefix: P/lib/python3/dist-packages (what /usr/bin/python3 reads for /usr).
set(SPHMAP_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")

# NO_EXTRAS: no link-time optimisation (it would relink everything for little gain here).
pybind11_add_module(sphmap_python MODULE NO_EXTRAS sphmap_module.cpp)
set_target_properties(sphmap_python PROPERTIES OUTPUT_NAME sphmap LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(sphmap_python PRIVATE sphmap_shared)
target_compile_options(sphmap_python PRIVATE -Wall -Wextra)
target_compile_definitions(sphmap_python PRIVATE SPHMAP_VERSION="${PROJECT_VERSION}")
file(RELATIVE_PATH SPHMAP_PY_TO_LIB /${SPHMAP_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(sphmap_python PROPERTIES INSTALL_RPATH "$ORIGIN/${SPHMAP_PY_TO_LIB}")
install(TARGETS sphmap_python LIBRARY DESTINATION ${SPHMAP_PYTHON_INSTALL_DIR})

# The pytest suite: one CTest test per tests/python/test_*.py, on the module in build/python.
if(SPHMAP_BUILD_TESTS)
  enable_testing()  # (the top level calls it after adding this folder)
  file(GLOB SPHMAP_PYTESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/python/test_*.py)
  foreach(file ${SPHMAP_PYTESTS})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME Python.${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -rfE ${file}
      WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/python)
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 300 LABELS python
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;SPHMAP_BIN=$<TARGET_FILE:sphmap_cli>;SPHMAP_SOURCE_DIR=${CMAKE_SOURCE_DIR};SPHMAP_TEST_TMP=${CMAKE_BINARY_DIR}/test_tmp/python/${name}")
  endforeach()
endif()
