find_package(GTest REQUIRED)

# Reference data lives beside the project (../shared/reference); CI has it there too. This is the
# default: $SINEW_REFERENCE_DIR overrides it when the tests run. Tests that need it and do not
# find it exit 77, which CTest reports as SKIPPED (SKIP_RETURN_CODE below).
set(SINEW_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/../shared/reference" CACHE PATH "OpenSim reference data")

# Every tests/test_*.cpp is one GoogleTest program, registered as one CTest test; its main() is
# test_support.cpp's (GoogleTest's, plus exit 77 when tests skipped for want of the reference).
file(GLOB SINEW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER SINEW_TEST_SOURCES EXCLUDE REGEX "test_support.cpp$")
foreach(src ${SINEW_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} test_support.cpp)
  # test_<module>_*.cpp links only its module, so modules can be built and tested alone.
  set(link sinew_core)
  foreach(module ${SINEW_MODULES})
    if(name MATCHES "^test_${module}_")
      set(link sinew_${module})
    endif()
  endforeach()
  target_link_libraries(${name} PRIVATE ${link} GTest::gtest)
  target_compile_options(${name} PRIVATE ${SINEW_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    SINEW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SINEW_REFERENCE_DIR="${SINEW_REFERENCE_DIR}"
    SINEW_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "SINEW_TEST_TMP=${CMAKE_BINARY_DIR}/test_tmp")
endforeach()

# Tests that drive the C ABI as a host does (the catalogue of bad inputs, threads) compile its
# source in beside the core, rather than linking libsinew.so next to the static core.
foreach(name test_bad_inputs test_threads test_hot_path test_abi_edges)
  if(TARGET ${name})
    target_sources(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src/abi/sinew_abi.cpp)
  endif()
endforeach()

# sinew_jacobian's test drives the C ABI the same way, with the ABI file that holds it.
if(TARGET test_abi_jacobian)
  target_sources(test_abi_jacobian PRIVATE ${CMAKE_SOURCE_DIR}/src/abi/sinew_abi.cpp
    ${CMAKE_SOURCE_DIR}/src/abi/jacobian_abi.cpp)
endif()

# The C ABI from a C program: the header must compile as C, and a model must integrate.
add_executable(c_abi_test c_abi_test.c)
target_link_libraries(c_abi_test PRIVATE sinew m)
target_compile_options(c_abi_test PRIVATE -Wall -Wextra -Wpedantic -std=c99)
target_compile_definitions(c_abi_test PRIVATE SINEW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME c_abi_test COMMAND c_abi_test)

# The CLI end to end, and consumers of the installed tree.
file(GLOB SINEW_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/script_*.sh)
foreach(script ${SINEW_SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${script})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "SINEW_BIN=$<TARGET_FILE:sinew_cli>;SINEW_SOURCE_DIR=${CMAKE_SOURCE_DIR};SINEW_BINARY_DIR=${CMAKE_BINARY_DIR};SINEW_REFERENCE_DEFAULT=${SINEW_REFERENCE_DIR}")
endforeach()

# The CLI's option parser lives in the sinew executable's sources; its test compiles it in.
if(TARGET test_cli_options)
  target_sources(test_cli_options PRIVATE ${CMAKE_SOURCE_DIR}/src/options/options.cpp)
endif()
# Exit code 77 is CTest's SKIPPED, for every test here: a program or script that lacks what it
# needs (the reference collection, Octave, Scilab) says so in one line and exits 77.
get_property(SINEW_ALL_TESTS DIRECTORY PROPERTY TESTS)
set_tests_properties(${SINEW_ALL_TESTS} PROPERTIES SKIP_RETURN_CODE 77)

# The C ABI's file readers, and the locale test reading a ControlSet through them and a CLI
# option value: their sources compiled in beside the core, as above.
foreach(name test_abi_files test_locale)
  if(TARGET ${name})
    target_sources(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src/abi/sinew_abi.cpp
      ${CMAKE_SOURCE_DIR}/src/abi/files_abi.cpp)
  endif()
endforeach()
if(TARGET test_locale)
  target_sources(test_locale PRIVATE ${CMAKE_SOURCE_DIR}/src/options/options.cpp)
endif()

# The linearisation's C ABI (tests/test_linearization.cpp), compiled in as above.
if(TARGET test_linearization)
  target_sources(test_linearization PRIVATE ${CMAKE_SOURCE_DIR}/src/abi/sinew_abi.cpp
    ${CMAKE_SOURCE_DIR}/src/abi/sinew_linearize.cpp)
endif()

# The sweep's spec and table (src/sweep, built beside the CLI).
if(TARGET test_sweep_spec AND TARGET sinew_sweep)
  target_link_libraries(test_sweep_spec PRIVATE sinew_sweep)
endif()
