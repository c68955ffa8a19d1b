# Optional build targets for the Octave MEX function and the Xcos block library, for the top
# level CMakeLists.txt to include() after the `sinew` target:
#   include(sfunction/hosts_octave_scilab.cmake)
# `sinew_mex` (only when mkoctfile is found) and `sinew_scicos` (only when Scilab's
# scicos_block4.h is found) run the scripts next to this file into the build directory. The
# tests (tests/script_octave.sh, tests/script_scilab.sh) build their own copies and do not
# need these targets.
find_program(SINEW_MKOCTFILE mkoctfile)
if(SINEW_MKOCTFILE)
  add_custom_target(sinew_mex
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/make_sinew_mex.sh $<TARGET_FILE_DIR:sinew> ${CMAKE_BINARY_DIR}
    DEPENDS sinew
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/sinew_mex.c
    COMMENT "mkoctfile --mex sinew_mex.c")
endif()
find_path(SINEW_SCICOS_INCLUDE scicos_block4.h PATHS /usr/include/scilab)
if(SINEW_SCICOS_INCLUDE)
  add_custom_target(sinew_scicos
    COMMAND ${CMAKE_COMMAND} -E env SCILAB_INCLUDE_DIR=${SINEW_SCICOS_INCLUDE}
            ${CMAKE_CURRENT_LIST_DIR}/make_sinew_scicos.sh $<TARGET_FILE_DIR:sinew> ${CMAKE_BINARY_DIR}
    DEPENDS sinew
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/sinew_scicos.c
    COMMENT "gcc sinew_scicos.c (Xcos block library)")
endif()
