# libFuzzer targets for the readers (configure with -DSINEW_FUZZ=ON and clang; scripts/fuzz.sh).
# Each links only the io module (and model, which it needs; fuzz_osim the plant), instrumented for coverage, ASan and
# UBSan by the top-level SINEW_FUZZ flags.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SINEW_FUZZ needs clang (libFuzzer): configure with CXX=clang++ CC=clang")
endif()
foreach(target fuzz_osim fuzz_storage fuzz_controls fuzz_setup)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE sinew_io)
  target_compile_options(${target} PRIVATE ${SINEW_WARNINGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# fuzz_osim builds the plant from what the reader accepts (Simbody sees the model).
target_link_libraries(fuzz_osim PRIVATE sinew_plant)
