# Installs the Python package (python/sinew) with a copy of libsinew beside it, where the
# package looks first after $SINEW_LIBRARY. include()d by the top-level CMakeLists.txt after
# the `sinew` target. SINEW_PYTHON_INSTALL_DIR is relative to the install prefix; its default
# is the interpreter's layout (Debian's python3 reads dist-packages, others site-packages).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_FOUND)
  set(sinew_python_version "${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}")
else()
  set(sinew_python_version "3")
endif()
if(EXISTS /etc/debian_version)
  set(sinew_python_packages dist-packages)
else()
  set(sinew_python_packages site-packages)
endif()
set(SINEW_PYTHON_INSTALL_DIR
  "lib/python${sinew_python_version}/${sinew_python_packages}"
  CACHE STRING "Where `cmake --install` puts the Python package, relative to the prefix")
install(DIRECTORY ${CMAKE_CURRENT_LIST_DIR}/sinew DESTINATION ${SINEW_PYTHON_INSTALL_DIR}
  FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(FILES $<TARGET_FILE:sinew> DESTINATION ${SINEW_PYTHON_INSTALL_DIR}/sinew
  RENAME libsinew.so)
