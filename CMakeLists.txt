cmake_minimum_required(VERSION 3.16)
project(Sinew VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()


option(SINEW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SINEW_BUILD_TESTS "Build the test suite" ON)
if(SINEW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# ThreadSanitizer (scripts/tsan.sh builds test_threads with it). Simbody, SUNDIALS and the
# standard library stay uninstrumented; nothing is suppressed.
option(SINEW_TSAN "Build with ThreadSanitizer" OFF)
if(SINEW_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
# libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh): the io and model modules are
# instrumented for the fuzzer, and with ASan and UBSan; build only the fuzz_* targets.
option(SINEW_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(SINEW_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Simbody REQUIRED)

# Simbody 3.7's StateImpl.h changes the layout of CacheEntryInfo with NDEBUG (fixed only in
# Simbody 3.8, simbody#738), so every translation unit that sees a Simbody header must be
# compiled as the Simbody found was: Debian's was built without NDEBUG, a Release build from
# source with it. Only a library built without NDEBUG exports
# CacheEntryInfo::recordPrerequisiteVersions. Our own checks use SINEW_ASSERT, not assert().
# src/plant/simbody_build.cpp checks the library loaded at run time against this choice.
set(SINEW_SIMBODY_NDEBUG AUTO CACHE STRING
  "Whether the Simbody found was built with NDEBUG: AUTO (detect with nm), ON or OFF")
set(simbody_debug_symbol "_ZN5SimTK14CacheEntryInfo26recordPrerequisiteVersionsERKNS_9StateImplE")
if(SINEW_SIMBODY_NDEBUG STREQUAL "AUTO")
  get_target_property(simtk_common_file SimTKcommon LOCATION)
  execute_process(COMMAND ${CMAKE_NM} -D --defined-only ${simtk_common_file}
    OUTPUT_VARIABLE simtk_common_symbols RESULT_VARIABLE nm_result ERROR_QUIET)
  if(NOT nm_result EQUAL 0)
    message(FATAL_ERROR "cannot list the symbols of ${simtk_common_file} with '${CMAKE_NM}'; "
      "set -DSINEW_SIMBODY_NDEBUG=ON or OFF (whether that Simbody was built with NDEBUG)")
  endif()
  string(FIND "${simtk_common_symbols}" "${simbody_debug_symbol}" debug_symbol_at)
  if(debug_symbol_at EQUAL -1)
    set(simbody_ndebug ON)
  else()
    set(simbody_ndebug OFF)
  endif()
  set(simbody_ndebug_source "detected in ${simtk_common_file}")
else()
  set(simbody_ndebug ${SINEW_SIMBODY_NDEBUG})
  set(simbody_ndebug_source "given as SINEW_SIMBODY_NDEBUG")
endif()
if(simbody_ndebug)
  message(STATUS "Simbody was built with NDEBUG (${simbody_ndebug_source}): compiling with -DNDEBUG")
  add_compile_definitions(NDEBUG)
  set(SINEW_SIMBODY_NDEBUG_VALUE 1)
else()
  message(STATUS "Simbody was built without NDEBUG (${simbody_ndebug_source}): "
    "compiling without NDEBUG")
  foreach(flags_var CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_FLAGS_RELWITHDEBINFO
          CMAKE_CXX_FLAGS_MINSIZEREL CMAKE_C_FLAGS_RELEASE CMAKE_C_FLAGS_RELWITHDEBINFO
          CMAKE_C_FLAGS_MINSIZEREL)
    string(REGEX REPLACE "(^| )[-/]DNDEBUG( |$)" " " ${flags_var} "${${flags_var}}")
  endforeach()
  set(SINEW_SIMBODY_NDEBUG_VALUE 0)
endif()
set_source_files_properties(src/plant/simbody_build.cpp PROPERTIES
  COMPILE_DEFINITIONS "SINEW_SIMBODY_NDEBUG=${SINEW_SIMBODY_NDEBUG_VALUE}")
file(WRITE ${CMAKE_BINARY_DIR}/sinew_simbody_ndebug.txt "${SINEW_SIMBODY_NDEBUG_VALUE}\n")
find_package(tinyxml2 REQUIRED)
find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial)
find_package(Threads REQUIRED)
find_package(urdfdom REQUIRED)  # URDF reader (liburdfdom-dev)

set(SINEW_WARNINGS -Wall -Wextra -Wpedantic)

# include/sinew/sinew.h states the version for hosts (SINEW_VERSION_MAJOR/MINOR/PATCH): it must
# be the project's.
foreach(part MAJOR MINOR PATCH)
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/sinew/sinew.h version_line
       REGEX "^#define SINEW_VERSION_${part} [0-9]+$")
  string(REGEX REPLACE ".* " "" header_version "${version_line}")
  if(NOT header_version STREQUAL "${PROJECT_VERSION_${part}}")
    message(FATAL_ERROR "include/sinew/sinew.h has SINEW_VERSION_${part} '${header_version}', "
      "the project's version is ${PROJECT_VERSION}: update the header")
  endif()
endforeach()

# The core, one static PIC library per module (a folder is one idea), in dependency order:
# model <- io, muscle, path <- plant <- tools. sinew_core bundles them for tools and tests.
# numerics (small-system SUNDIALS operations) stands alone: the tools and the stub host use it.
set(SINEW_MODULES model io muscle path plant numerics tools)
set(SINEW_DEPS_model "")
set(SINEW_DEPS_io sinew_model)
set(SINEW_DEPS_muscle sinew_model sinew_io)
set(SINEW_DEPS_path sinew_model)
set(SINEW_DEPS_plant sinew_model sinew_muscle sinew_path sinew_io)
set(SINEW_DEPS_numerics "")
set(SINEW_DEPS_tools sinew_plant sinew_io sinew_numerics)
foreach(module ${SINEW_MODULES})
  file(GLOB module_sources CONFIGURE_DEPENDS src/${module}/*.cpp)
  if(NOT module_sources)
    set(module_sources ${CMAKE_CURRENT_SOURCE_DIR}/cmake/empty.cpp)
  endif()
  add_library(sinew_${module} STATIC ${module_sources})
  target_include_directories(sinew_${module} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    ${Simbody_INCLUDE_DIR})
  target_link_libraries(sinew_${module} PUBLIC ${SINEW_DEPS_${module}})
  target_compile_options(sinew_${module} PRIVATE ${SINEW_WARNINGS})
  target_compile_definitions(sinew_${module} PUBLIC SINEW_VERSION_STRING="${PROJECT_VERSION}")
  # Hidden: libsinew.so exports the C ABI only, so calls inside the core are direct (no PLT,
  # no interposition) and the library's symbol table stays small.
  set_target_properties(sinew_${module} PROPERTIES CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
endforeach()
# SUNDIALS before Simbody on every link line: Debian's libSimTKmath exports an old copy of
# SUNDIALS' N_V* vector functions, and whichever library comes first supplies them to the
# whole process (CVODE crashes in cvEwtSet with SimTKmath's).
# model, io and muscle use no Simbody; path uses SimTKcommon's vectors and transforms alone.
target_link_libraries(sinew_path PUBLIC SimTKcommon)
target_link_libraries(sinew_plant PUBLIC SUNDIALS::nvecserial SUNDIALS::cvode
  ${Simbody_LIBRARIES} Threads::Threads)
target_link_libraries(sinew_io PUBLIC tinyxml2::tinyxml2 urdfdom::urdfdom_model)
# zlib-compressed .vtp meshes (src/io/vtp_reader.cpp); without zlib they are refused clearly.
find_package(ZLIB)
if(ZLIB_FOUND)
  target_link_libraries(sinew_io PUBLIC ZLIB::ZLIB)
  target_compile_definitions(sinew_io PUBLIC SINEW_HAVE_ZLIB)
endif()
target_link_libraries(sinew_numerics PUBLIC SUNDIALS::cvode SUNDIALS::nvecserial)
target_link_libraries(sinew_tools PUBLIC SUNDIALS::cvode SUNDIALS::nvecserial)
add_library(sinew_core INTERFACE)
target_link_libraries(sinew_core INTERFACE sinew_tools sinew_numerics sinew_plant sinew_io
  sinew_path sinew_muscle sinew_model)

# The public shared library: the flat C ABI of include/sinew/sinew.h over the core.
file(GLOB SINEW_ABI_SOURCES CONFIGURE_DEPENDS src/abi/*.cpp)
add_library(sinew SHARED ${SINEW_ABI_SOURCES})
target_link_libraries(sinew PRIVATE sinew_core)
target_include_directories(sinew PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_options(sinew PRIVATE ${SINEW_WARNINGS})
set_target_properties(sinew PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_definitions(sinew PRIVATE SINEW_BUILDING_LIBRARY)
add_library(Sinew::sinew ALIAS sinew)

# The command-line tool: forward, info, analyze, compare, ...
# The commands are a module (sinew_commands.so) that the `sinew` executable, a thin launcher,
# loads only when a command needs it: `sinew --version` loads none of the libraries.
file(GLOB SINEW_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
# The option parser of every command, the stub host's (simulate, demo, tune) too.
add_library(sinew_cli_options STATIC src/options/options.cpp)
target_include_directories(sinew_cli_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(sinew_cli_options PRIVATE ${SINEW_WARNINGS})
set_target_properties(sinew_cli_options PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(sinew_commands MODULE ${SINEW_CLI_SOURCES})
set_target_properties(sinew_commands PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(sinew_commands PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial sinew_core
  sinew_cli_options)
# Its runpath names the directories of the shared libraries it needs that the loader does not
# search by default (none where Simbody and SUNDIALS are system packages), the same in the
# build tree and installed: CMake pads a build-tree runpath shorter than the install's with
# colons, and an empty entry makes the loader search the working directory.
set(sinew_commands_runpath "")
set(sinew_system_lib_dirs "")
foreach(dir IN LISTS CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES CMAKE_PLATFORM_IMPLICIT_LINK_DIRECTORIES)
  get_filename_component(dir "${dir}" REALPATH)
  list(APPEND sinew_system_lib_dirs "${dir}")
endforeach()
# The dependencies' library files: imported targets by their location, interface targets (such
# as SUNDIALS::cvode, an alias of SUNDIALS::cvode_shared) through what they link.
set(sinew_pending ${Simbody_LIBRARIES} SUNDIALS::cvode SUNDIALS::nvecserial tinyxml2::tinyxml2
  urdfdom::urdfdom_model)
set(sinew_seen "")
while(sinew_pending)
  list(GET sinew_pending 0 dependency)
  list(REMOVE_AT sinew_pending 0)
  if(dependency IN_LIST sinew_seen)
    continue()
  endif()
  list(APPEND sinew_seen "${dependency}")
  set(dependency_file "${dependency}")
  if(TARGET ${dependency})
    get_target_property(dependency_type ${dependency} TYPE)
    set(dependency_file "")
    if(dependency_type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(linked ${dependency} INTERFACE_LINK_LIBRARIES)
      if(linked)
        list(APPEND sinew_pending ${linked})
      endif()
    elseif(dependency_type STREQUAL "SHARED_LIBRARY" OR dependency_type STREQUAL "UNKNOWN_LIBRARY")
      get_target_property(dependency_file ${dependency} LOCATION)
    endif()
  endif()
  if(dependency_file AND IS_ABSOLUTE "${dependency_file}")
    get_filename_component(dependency_dir "${dependency_file}" DIRECTORY)
    get_filename_component(dependency_dir "${dependency_dir}" REALPATH)
    if(NOT dependency_dir IN_LIST sinew_system_lib_dirs
       AND NOT dependency_dir IN_LIST sinew_commands_runpath)
      list(APPEND sinew_commands_runpath "${dependency_dir}")
    endif()
  endif()
endwhile()
if(sinew_commands_runpath)
  message(STATUS "sinew_commands runpath: ${sinew_commands_runpath}")
  set_target_properties(sinew_commands PROPERTIES BUILD_RPATH "${sinew_commands_runpath}"
    INSTALL_RPATH "${sinew_commands_runpath}" BUILD_RPATH_USE_ORIGIN OFF)
else()
  set_target_properties(sinew_commands PROPERTIES SKIP_BUILD_RPATH ON)
endif()
target_compile_options(sinew_commands PRIVATE ${SINEW_WARNINGS})
add_executable(sinew_cli src/launcher/launcher.cpp)
set_target_properties(sinew_cli PROPERTIES OUTPUT_NAME sinew)
target_link_libraries(sinew_cli PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(sinew_cli PRIVATE ${SINEW_WARNINGS})
include(GNUInstallDirs)
file(RELATIVE_PATH sinew_bin_to_commands ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
  ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/sinew)
target_compile_definitions(sinew_cli PRIVATE SINEW_VERSION_STRING="${PROJECT_VERSION}"
  SINEW_COMMANDS_INSTALLED="${sinew_bin_to_commands}/")
add_dependencies(sinew_cli sinew_commands)

add_subdirectory(hosts/stub)
# `sinew simulate` runs the stub host; SUNDIALS first (see sinew_model above).
target_link_libraries(sinew_commands PRIVATE sinew_stubhost SUNDIALS::cvode SUNDIALS::nvecserial)
add_dependencies(sinew_commands sinew_sfun)
target_link_libraries(sinew_commands PRIVATE sinew_stub_demo)
sinew_stub_sundials_first(sinew_commands)
add_subdirectory(src/sweep)  # `sinew sweep` and sinew-sweep-mpi
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/fmu/CMakeLists.txt)
  add_subdirectory(src/fmu)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hosts/fmi/CMakeLists.txt)
  add_subdirectory(hosts/fmi)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(SINEW_FUZZ)
  add_subdirectory(fuzz)
endif()
if(SINEW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Install and export, so other CMake projects can find_package(Sinew).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS sinew EXPORT SinewTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS sinew_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS sinew_commands LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/sinew)
install(DIRECTORY include/sinew DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The bundled models and controls: the CLI's defaults (presets, demos) look for them in
# <prefix>/share/sinew/models beside the installed bin/.
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sinew/models)
install(FILES scripts/plot_states.py DESTINATION ${CMAKE_INSTALL_DATADIR}/sinew/scripts)
install(EXPORT SinewTargets NAMESPACE Sinew:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Sinew)
configure_package_config_file(cmake/SinewConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/SinewConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Sinew)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/SinewConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/SinewConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/SinewConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Sinew)

# The Python package, with a copy of the library beside it (python/install.cmake).
include(python/install.cmake)
