// How `sinew sweep` runs under Open MPI without loading MPI in any other command: when mpirun
// started the process (OMPI_COMM_WORLD_SIZE is set), `sinew sweep` replaces itself (execv) with
// sinew-sweep-mpi from its own folder, the one program linked to libmpi, passing the parsed
// options in a fixed internal form.
#pragma once
#include <string>
#include <vector>

#include "sweep/sweep_command.h"

namespace sinew::sweep {

// Whether mpirun (Open MPI) started this process.
bool under_mpirun();

// The arguments sinew-sweep-mpi takes: SPEC [--output F] [--sto-dir D] [--resume] [--quiet].
std::vector<std::string> mpi_arguments(const SweepOptions &options);
// Their inverse; throws sinew::Error on anything else.
SweepOptions parse_mpi_arguments(int argc, char **argv);

// Execs sinew-sweep-mpi; returns only on failure (exit code 1, told on stderr).
int exec_mpi_sweep(const SweepOptions &options);

}  // namespace sinew::sweep
