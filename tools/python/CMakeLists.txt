# The Python module `qsphere` (pybind11 2.10 from Debian) into build/python/, for the Python the
# top level found (Debian's /usr/bin/python3).
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)
# NO_EXTRAS: no link-time optimisation (the libraries have their optimisation levels; LTO of the module alone
# costs a minute of linking on 2 cores for no measured gain).
pybind11_add_module(qsphere_python NO_EXTRAS qsphere_module.cpp json_to_python.cpp)
set_target_properties(qsphere_python PROPERTIES OUTPUT_NAME qsphere LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_include_directories(qsphere_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(qsphere_python PRIVATE qsphere_study qsphere::geometry qsphere::optimize qsphere::dem TBB::tbb)

# cmake --install: the module in lib/python3/dist-packages under the prefix (PYTHONPATH names it).
install(TARGETS qsphere_python LIBRARY DESTINATION lib/python3/dist-packages)
