# The Python module `vergence` (pybind11): build/python/vergence/ holds __init__.py and the
# compiled _vergence*.so, so PYTHONPATH=build/python imports it; `cmake --install` puts the
# package in VERGENCE_PYTHON_INSTALL_DIR (default: the system Python's platform-specific
# site directory, Python3_SITEARCH).
set(VERGENCE_PYTHON_INSTALL_DIR "${Python3_SITEARCH}" CACHE PATH
    "Where cmake --install puts the vergence Python package")
set(package_dir ${CMAKE_BINARY_DIR}/python/vergence)

pybind11_add_module(_vergence MODULE src/module.cc src/geometry.cc src/stability.cc src/sim.cc
                    src/calibration.cc)
target_link_libraries(_vergence PRIVATE vergence_stability vergence_geometry vergence_io
                      vergence_sim vergence_calibration vergence_report vergence_plugins vergence_control
                      vergence_util)
# Installed, the module finds the vergence libraries in the installed lib folder.
set_target_properties(_vergence PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir}
                      INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}"
                      INSTALL_RPATH_USE_LINK_PATH TRUE)

# The pure-Python part of the package, copied next to the module.
set(py_sources vergence/__init__.py)
foreach(f ${py_sources})
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f}
                             ${CMAKE_BINARY_DIR}/python/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND py_outputs ${CMAKE_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(vergence_python_files ALL DEPENDS ${py_outputs})
add_dependencies(_vergence vergence_python_files)

install(TARGETS _vergence LIBRARY DESTINATION ${VERGENCE_PYTHON_INSTALL_DIR}/vergence)
install(FILES ${py_sources} DESTINATION ${VERGENCE_PYTHON_INSTALL_DIR}/vergence)

if(VERGENCE_BUILD_TESTS)
  # The pytest suite (tests/python) and the example notebook, run against this build.
  set(py_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "VERGENCE_BINARY=$<TARGET_FILE:vergence>"
             "VERGENCE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME python_pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --ignore=${PROJECT_SOURCE_DIR}/tests/python/test_gil.py
                   ${PROJECT_SOURCE_DIR}/tests/python
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(python_pytest PROPERTIES ENVIRONMENT "${py_env}" TIMEOUT 900)
  # Two Python threads against one: alone on the machine, so other tests cannot steal a core.
  add_test(NAME python_gil_released
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/tests/python/test_gil.py
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(python_gil_released PROPERTIES ENVIRONMENT "${py_env}" TIMEOUT 300
                       RUN_SERIAL TRUE)
  # Executed into the build folder (the committed notebook is never overwritten).
  add_test(NAME python_notebook
           COMMAND ${Python3_EXECUTABLE} -m jupyter nbconvert --to notebook --execute
                   --ExecutePreprocessor.timeout=600
                   --output-dir ${CMAKE_BINARY_DIR}/notebooks --output real_recording.ipynb
                   ${PROJECT_SOURCE_DIR}/examples/notebooks/real_recording.ipynb
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_notebook PROPERTIES ENVIRONMENT "${py_env}" TIMEOUT 900)
endif()
