# `sinew sweep` (docs/sweeps.md): the spec, the runs (pole demo, forward tool, stub-host
# diagram), the table and the worker threads, as the static library sinew_sweep linked into the
# sinew executable; and sinew-sweep-mpi, the same sweep on Open MPI, a separate program so that
# no other command loads libmpi (sweep_mpi_launch.h).
find_package(nlohmann_json 3.9 REQUIRED)  # the spec format (nlohmann-json3-dev)
file(GLOB SINEW_SWEEP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sinew_sweep STATIC ${SINEW_SWEEP_SOURCES})
target_include_directories(sinew_sweep PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(sinew_sweep PUBLIC sinew_stub_demo sinew_stubhost SUNDIALS::cvode
  SUNDIALS::nvecserial sinew_core Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(sinew_sweep PRIVATE ${SINEW_WARNINGS})
target_link_libraries(sinew_commands PRIVATE sinew_sweep)

find_package(MPI COMPONENTS CXX)  # Open MPI: libopenmpi-dev
if(MPI_CXX_FOUND)
  add_executable(sinew_sweep_mpi ${CMAKE_CURRENT_SOURCE_DIR}/mpi/sweep_mpi_main.cpp)
  set_target_properties(sinew_sweep_mpi PROPERTIES OUTPUT_NAME sinew-sweep-mpi
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  target_link_libraries(sinew_sweep_mpi PRIVATE sinew_sweep MPI::MPI_CXX)
  target_compile_options(sinew_sweep_mpi PRIVATE ${SINEW_WARNINGS})
  sinew_stub_sundials_first(sinew_sweep_mpi)
  add_dependencies(sinew_commands sinew_sweep_mpi)  # `sinew sweep` under mpirun execs it
  include(GNUInstallDirs)
  install(TARGETS sinew_sweep_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "Open MPI not found (libopenmpi-dev): `sinew sweep` runs on one machine only")
endif()
