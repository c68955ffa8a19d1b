// Named matrices and name lists in a file: Octave's text format (`load lin.txt` in Octave or
// MATLAB-compatible readers of it) or numpy's .npz (`numpy.load`), chosen by the extension.
#pragma once
#include <string>
#include <vector>

namespace sinew::cli {

struct NamedMatrix {
    std::string name;
    int rows = 0, cols = 0;
    std::vector<double> values;  // row-major, rows * cols
};

struct NamedStrings {
    std::string name;
    std::vector<std::string> values;
};

struct MatrixFile {
    std::string comment;  // one line for the text format's header
    std::vector<NamedMatrix> matrices;
    std::vector<NamedStrings> strings;
};

// Writes `file` to path (".txt": Octave text, ".npz": numpy) through path + ".partial", so an
// earlier file is replaced only by a complete one. Throws sinew::Error for another extension
// or a file that cannot be written.
void write_matrix_file(const std::string &path, const MatrixFile &file);

// The two formats as bytes.
std::string octave_text(const MatrixFile &file);
std::string npz_bytes(const MatrixFile &file);

}  // namespace sinew::cli
