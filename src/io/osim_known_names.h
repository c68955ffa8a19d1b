// The child elements OpenSim defines for each .osim element type Sinew reads, so that a typo
// (<max_isometric_forc>, <gravty>) is reported instead of silently falling back to a default.
// Each type lists the names Sinew reads and the names it ignores on purpose (visual
// properties, bookkeeping); any other child is unknown. Types without a list (those Sinew does
// not read, and the plain property or list elements such as <objects> or <frames>) are not
// checked themselves, but their children are. Internal to the io module.
#pragma once
#include <string>
#include <vector>

namespace tinyxml2 {
class XMLElement;
}

namespace sinew::osimnames {

// Appends one message per unknown child element found under `e` (e itself included), in
// document order: "file:line: Type 'name': unknown element <child> (did you mean known?)".
// Ignored subtrees (visual properties) are not entered. Returns the number appended.
std::size_t find_unknown_children(const tinyxml2::XMLElement *e, const std::string &file,
                                  std::vector<std::string> &messages);

// Whether `name` is a visual-only property (geometry, colours, display settings): it changes
// nothing Sinew computes, so readers skip it.
bool is_visual_element(const std::string &name);

// Whether `type` has a list of known children (for tests).
bool has_known_children(const std::string &type);

// The children Sinew reads for `type` (empty for a type without a list): the properties a
// `set=` load option may name on a force of that type.
std::vector<std::string> read_children(const std::string &type);

}  // namespace sinew::osimnames
