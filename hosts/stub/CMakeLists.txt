# The stub host: a Simulink-like engine (SimStruct emulation, solvers, blocks, diagram
# descriptions) that loads S-functions compiled against its own simstruc.h and drives them in
# Simulink's calling order. It runs sfunction/sinew_sfun.c, the very file Simulink's mex builds.
#
# Targets:
#   sinew_stubhost    static library: the engine, and sinew_stub_simulate_main for `sinew simulate`
#   sinew_sfun        the S-function (sfunction/sinew_sfun.c) as a module over libsinew
#   sinew_fake        a stand-in libsinew (one test ODE) for the host's own tests
#   sinew_sfun_fake   the same S-function source as a module over sinew_fake
#   sinew_stubhost_cli  the executable sinew-stubhost
#   sinew_stub_demo   static library: `sinew demo pole` (sinew_stub_demo_main) and `sinew tune
#                     pole` (sinew_stub_tune_main), the closed-loop pole balance; links the core
#                     for static optimisation and muscle gains
#   sinew_pole_demo   the executable sinew-pole-demo (the same as `sinew demo pole`)
set(SINEW_STUB_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(SINEW_STUB_SFUN_DIR ${SINEW_STUB_ROOT}/sfunction)
if(NOT DEFINED SINEW_WARNINGS)
  set(SINEW_WARNINGS -Wall -Wextra -Wpedantic)
endif()
if(NOT TARGET SUNDIALS::cvode)
  find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial)
endif()

file(GLOB SINEW_STUB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sinew_stubhost STATIC ${SINEW_STUB_SOURCES})
# `sinew simulate` declares its options on the CLI's one parser.
target_link_libraries(sinew_stubhost PUBLIC sinew_cli_options)
target_include_directories(sinew_stubhost PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/src
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${SINEW_STUB_SFUN_DIR}
  ${SINEW_STUB_ROOT}/include)
target_include_directories(sinew_stubhost PRIVATE ${SINEW_STUB_ROOT}/src)
target_link_libraries(sinew_stubhost PUBLIC SUNDIALS::cvode SUNDIALS::nvecserial ${CMAKE_DL_LIBS})
# Its CVODE's small-system vector, matrix and LU operations (src/numerics, shared with the
# forward tool).
target_link_libraries(sinew_stubhost PUBLIC sinew_numerics)
# The controlset and table blocks read files with the readers the C ABI serves (src/io, linked
# statically with hidden symbols: linking libsinew itself would put its C symbols in the
# process's global scope, where the stand-in library's S-function would bind to them). PUBLIC:
# blocks.h holds their curves.
target_link_libraries(sinew_stubhost PUBLIC sinew_io)
target_compile_options(sinew_stubhost PRIVATE ${SINEW_WARNINGS})
# The source tree's models/, where a build tree's programs find their bundled files
# (bundled_files.h; an installed tree has them in share/sinew).
get_filename_component(SINEW_STUB_SOURCE_ROOT ${SINEW_STUB_ROOT} ABSOLUTE)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/bundled_files.cpp PROPERTIES
  COMPILE_DEFINITIONS SINEW_STUB_SOURCE_DIR="${SINEW_STUB_SOURCE_ROOT}")
set_target_properties(sinew_stubhost PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)

# One S-function module: sinew_sfun.c compiled as mex would (MATLAB_MEX_FILE), against the
# stub's simstruc.h, linked to a library implementing include/sinew/sinew.h.
function(sinew_stub_add_sfunction target abi_library)
  add_library(${target} MODULE ${SINEW_STUB_SFUN_DIR}/sinew_sfun.c)
  target_include_directories(${target} PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/include ${SINEW_STUB_SFUN_DIR} ${SINEW_STUB_ROOT}/include)
  target_compile_definitions(${target} PRIVATE MATLAB_MEX_FILE)
  target_compile_options(${target} PRIVATE ${SINEW_WARNINGS})
  target_link_libraries(${target} PRIVATE ${abi_library} m)
  set_target_properties(${target} PROPERTIES PREFIX "" C_STANDARD 99 C_EXTENSIONS OFF
    C_VISIBILITY_PRESET hidden)
endfunction()

# The stand-in library and its S-function, for tests that must not depend on the real model.
# Its controls and storage calls are the real library's (src/abi/files_abi.cpp, which asks
# the model only through the ABI, here the fake's).
add_library(sinew_fake SHARED ${CMAKE_CURRENT_SOURCE_DIR}/tests/fake_sinew.c
  ${SINEW_STUB_ROOT}/src/abi/files_abi.cpp)
target_include_directories(sinew_fake PRIVATE ${SINEW_STUB_ROOT}/include)
target_link_libraries(sinew_fake PRIVATE sinew_io m)
target_compile_options(sinew_fake PRIVATE ${SINEW_WARNINGS})
target_compile_definitions(sinew_fake PRIVATE SINEW_BUILDING_LIBRARY)
set_target_properties(sinew_fake PROPERTIES C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
sinew_stub_add_sfunction(sinew_sfun_fake sinew_fake)

if(TARGET sinew)
  sinew_stub_add_sfunction(sinew_sfun sinew)
  target_compile_definitions(sinew_stubhost PRIVATE
    SINEW_STUB_DEFAULT_SFUNCTION="$<TARGET_FILE:sinew_sfun>")
  # Installed in lib/sinew/ (libsinew one folder up); an installed sinew finds it from its own
  # folder (default_sfunction_module), so the install does not depend on the build tree.
  include(GNUInstallDirs)
  install(TARGETS sinew_sfun LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/sinew)
  set_target_properties(sinew_sfun PROPERTIES INSTALL_RPATH "$ORIGIN/..")
  file(RELATIVE_PATH sinew_stub_bin_to_sfun ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
    ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/sinew)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/description.cpp PROPERTIES
    COMPILE_DEFINITIONS
    SINEW_STUB_INSTALLED_SFUNCTION="${sinew_stub_bin_to_sfun}/$<TARGET_FILE_NAME:sinew_sfun>")
endif()

add_executable(sinew_stubhost_cli ${CMAKE_CURRENT_SOURCE_DIR}/tools/stubhost_main.cpp)
set_target_properties(sinew_stubhost_cli PROPERTIES OUTPUT_NAME sinew-stubhost)
target_link_libraries(sinew_stubhost_cli PRIVATE sinew_stubhost)
target_compile_options(sinew_stubhost_cli PRIVATE ${SINEW_WARNINGS})
if(TARGET sinew_sfun)
  add_dependencies(sinew_stubhost_cli sinew_sfun)
endif()

# CMake's link line puts Simbody before SUNDIALS for targets that link the core and the stub host
# (and --as-needed then drops libsundials_nvecserial): name the SUNDIALS libraries first, in the
# link options, which come before the objects, so they lead the executable's DT_NEEDED list.
function(sinew_stub_sundials_first target)
  set_property(TARGET ${target} APPEND PROPERTY LINK_OPTIONS "LINKER:--no-as-needed"
    "$<TARGET_FILE:SUNDIALS::nvecserial_shared>" "$<TARGET_FILE:SUNDIALS::cvode_shared>" "LINKER:--as-needed")
endfunction()

# The closed-loop demo. It builds its diagram from the model (static optimisation, moment arms),
# so unlike the engine it links the core.
if(TARGET sinew_core)
  get_filename_component(SINEW_STUB_ABS_ROOT ${SINEW_STUB_ROOT} ABSOLUTE)
  file(GLOB SINEW_STUB_DEMO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/demo/*.cpp)
  add_library(sinew_stub_demo STATIC ${SINEW_STUB_DEMO_SOURCES})
  target_include_directories(sinew_stub_demo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/demo)
  # The demo's options are declared on the command line's one parser (src/options/options.h).
  target_link_libraries(sinew_stub_demo PUBLIC sinew_cli_options)
  # SUNDIALS before Simbody (see sinew_stub_attach_tests below).
  target_link_libraries(sinew_stub_demo PUBLIC sinew_stubhost SUNDIALS::cvode SUNDIALS::nvecserial
    sinew_core)
  target_compile_options(sinew_stub_demo PRIVATE ${SINEW_WARNINGS})
  target_compile_definitions(sinew_stub_demo PRIVATE SINEW_STUB_SOURCE_DIR="${SINEW_STUB_ABS_ROOT}")
  add_executable(sinew_pole_demo ${CMAKE_CURRENT_SOURCE_DIR}/tools/pole_demo_main.cpp)
  set_target_properties(sinew_pole_demo PROPERTIES OUTPUT_NAME sinew-pole-demo)
  target_link_libraries(sinew_pole_demo PRIVATE sinew_stub_demo)
  target_compile_options(sinew_pole_demo PRIVATE ${SINEW_WARNINGS})
  sinew_stub_sundials_first(sinew_pole_demo)
  if(TARGET sinew_sfun)
    add_dependencies(sinew_stub_demo sinew_sfun)
  endif()
endif()

# The tests are tests/test_stubhost_*.cpp, made by tests/CMakeLists.txt after this directory:
# a call deferred to the end of the top-level directory adds what they need.
function(sinew_stub_attach_tests)
  foreach(test test_stubhost_solvers test_stubhost_sequence test_stubhost_errors test_open_loop)
    if(TARGET ${test})
      # sinew_stubhost (and so SUNDIALS) first: Debian's libSimTKmath 3.7 exports an old copy of
      # SUNDIALS' N_V* serial vector functions, and whichever library comes first in the link
      # order provides them to the whole process.
      get_target_property(sinew_stub_libs ${test} LINK_LIBRARIES)
      if(NOT sinew_stub_libs)
        set(sinew_stub_libs "")
      endif()
      set_target_properties(${test} PROPERTIES LINK_LIBRARIES
        "sinew_stubhost;SUNDIALS::cvode;SUNDIALS::nvecserial;${sinew_stub_libs}")
      add_dependencies(${test} sinew_sfun_fake)
      target_compile_definitions(${test} PRIVATE
        SINEW_STUB_FAKE_SFUNCTION="$<TARGET_FILE:sinew_sfun_fake>")
      if(TARGET sinew_sfun)
        add_dependencies(${test} sinew_sfun)
        target_compile_definitions(${test} PRIVATE SINEW_STUB_SFUNCTION="$<TARGET_FILE:sinew_sfun>")
      endif()
    endif()
  endforeach()
  # The closed-loop test and the closed-loop bench programs run the pole demo.
  foreach(target test_closed_loop test_closed_loop_solvers bench_closed_loop tune_pole)
    if(TARGET ${target} AND TARGET sinew_stub_demo)
      get_target_property(sinew_stub_libs ${target} LINK_LIBRARIES)
      if(NOT sinew_stub_libs)
        set(sinew_stub_libs "")
      endif()
      set_target_properties(${target} PROPERTIES LINK_LIBRARIES
        "sinew_stub_demo;SUNDIALS::cvode;SUNDIALS::nvecserial;${sinew_stub_libs}")
      add_dependencies(${target} sinew_sfun)
      target_compile_definitions(${target} PRIVATE SINEW_STUB_SFUNCTION="$<TARGET_FILE:sinew_sfun>")
      sinew_stub_sundials_first(${target})
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL sinew_stub_attach_tests)
