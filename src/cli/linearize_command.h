// `sinew linearize MODEL --states F.sto [--time T] [--inputs ...] -o lin.txt|lin.npz`
// (docs/linearization.md).
#pragma once

namespace sinew::cli {

// argv[1] is "linearize"; returns the exit code (0 ok, 1 failed, 2 usage error).
int linearize_main(int argc, char **argv);

}  // namespace sinew::cli
