# The FMI 2.0 Model Exchange binary: src/fmu/*.cpp, a client of the C ABI (src/abi compiled in,
# not libsinew.so) over the statically linked core, as a module
# (sinew_fmu.so, no "lib" prefix) placed beside the sinew executable, where `sinew export-fmu`
# finds it and copies it into each FMU as binaries/linux64/<modelIdentifier>.so. It exports the
# fmi2* functions only (a version script hides the core), and depends on system shared
# libraries alone (Simbody, tinyxml2, libstdc++; see `ldd`), not on the build tree.
file(GLOB SINEW_FMU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sinew_fmu MODULE ${SINEW_FMU_SOURCES} ${SINEW_ABI_SOURCES})
target_link_libraries(sinew_fmu PRIVATE sinew_core)
target_compile_options(sinew_fmu PRIVATE ${SINEW_WARNINGS})
target_link_options(sinew_fmu PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/fmu_exports.map -Wl,--as-needed
  -Wl,--no-undefined)
set_target_properties(sinew_fmu PROPERTIES PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fmu_exports.map)
install(TARGETS sinew_fmu LIBRARY DESTINATION lib/sinew)

if(TARGET sinew_cli)
  add_dependencies(sinew_cli sinew_fmu)  # `sinew export-fmu` needs the binary beside it
endif()

# The compiler and flags that compile fmu2.cpp, one per line, for tests/script_fmu_headers.sh,
# which compiles it again (syntax only) against the FMI standard's own headers, and
# tests/script_simbody_mismatch.sh (which also links libSimTKcommon from the -L folder).
# (/usr/include is left out: as a -I folder it breaks libstdc++'s #include_next.)
set(fmu_includes "$<TARGET_PROPERTY:sinew_plant,INTERFACE_INCLUDE_DIRECTORIES>")
set(fmu_includes "$<FILTER:$<REMOVE_DUPLICATES:${fmu_includes}>,EXCLUDE,^/usr/include/?$>")
set(fmu_defines "$<REMOVE_DUPLICATES:$<TARGET_PROPERTY:sinew_plant,INTERFACE_COMPILE_DEFINITIONS>>")
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/sinew_fmu_syntax_flags.txt CONTENT
  "${CMAKE_CXX_COMPILER}\n-std=c++17\n-I$<JOIN:${fmu_includes},\n-I>\n-D$<JOIN:${fmu_defines},\n-D>\n-L${Simbody_LIB_DIR}\n")
