// A controls file as every host reads it (docs/controls.md): an OpenSim ControlSet .xml, or a
// storage table (.sto/.mot, told apart by the file name's ending) whose columns after time are
// one control each (linear between rows, end values held). On top of read_control_set, a file
// must give at least one control and every ControlLinear at least one node, and a table's
// times must not decrease; errors (sinew::Error) name the file, the line or row and the value.
#pragma once
#include <string>

#include "io/control_set.h"
#include "io/storage.h"

namespace sinew {

ControlSet read_controls_file(const std::string &path);

// The controls of a storage table (see above); `path` is named in messages.
ControlSet controls_from_table(const Storage &table, const std::string &path);

// The input a control feeds when no input has the control's own name: the name without a
// leading path and a trailing ".excitation" ("/forceset/BIClong.excitation" -> "BIClong").
std::string control_target(const std::string &control_name);

// Index of the control feeding the input `input`: the control named exactly so, else the first
// whose control_target is `input`; -1 if none.
int control_for_input(const ControlSet &controls, const std::string &input);

}  // namespace sinew
