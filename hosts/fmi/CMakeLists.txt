# A small FMI 2.0 Model Exchange importer (sinew-fmi-run): unpacks an FMU, dlopens its binary,
# and integrates it with its own Dormand-Prince 5(4) method. It reads the controls file through
# Sinew's C ABI (libsinew) and touches the FMU only through the fmi2* functions, declared by the
# standard's headers or its own copy (src/fmi2_types.h), never by the FMU binary's.
add_library(sinew_fmihost STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/fmi2_importer.cpp)
target_include_directories(sinew_fmihost PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sinew_fmihost PUBLIC tinyxml2::tinyxml2 ${CMAKE_DL_LIBS})
target_compile_options(sinew_fmihost PRIVATE ${SINEW_WARNINGS})
# The FMI types and function types from the standard's own headers when the reference collection
# has them (then a mistake in Sinew's src/fmu/fmi2_api.h cannot hide behind the importer), else
# from Sinew's header, written from the standard.
if(DEFINED SINEW_REFERENCE_DIR)
  set(fmi2_headers ${SINEW_REFERENCE_DIR}/fmi2/headers)
else()
  set(fmi2_headers ${CMAKE_SOURCE_DIR}/../shared/reference/fmi2/headers)
endif()
if(EXISTS ${fmi2_headers}/fmi2FunctionTypes.h)
  message(STATUS "FMI importer: the standard's headers in ${fmi2_headers}")
  target_include_directories(sinew_fmihost PUBLIC ${fmi2_headers})
  target_compile_definitions(sinew_fmihost PUBLIC SINEW_FMI2_STANDARD_HEADERS)
else()
  message(STATUS "FMI importer: Sinew's src/fmu/fmi2_api.h (no standard headers in ${fmi2_headers})")
endif()

add_executable(sinew_fmi_run ${CMAKE_CURRENT_SOURCE_DIR}/tools/fmi_run_main.cpp)
set_target_properties(sinew_fmi_run PROPERTIES OUTPUT_NAME sinew-fmi-run
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(sinew_fmi_run PRIVATE sinew_fmihost sinew)
target_compile_options(sinew_fmi_run PRIVATE ${SINEW_WARNINGS})
