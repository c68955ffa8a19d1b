#include "io/setup_xml.h"

#include <cstring>

#include "io/io_text.h"
#include "model/error.h"

namespace sinew::setupxml {

using tinyxml2::XMLElement;

void load(tinyxml2::XMLDocument &doc, const std::string &path) {
    tinyxml2::XMLError rc = doc.LoadFile(path.c_str());
    if (rc == tinyxml2::XML_ERROR_FILE_NOT_FOUND ||
        rc == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED) {
        throw Error(path + ": cannot open the file");
    }
    if (rc != tinyxml2::XML_SUCCESS) {
        const char *msg = doc.ErrorStr();
        throw Error(path + ":" + std::to_string(doc.ErrorLineNum()) +
                    ": XML error: " + (msg ? msg : "unknown"));
    }
}

void parse(tinyxml2::XMLDocument &doc, const std::string &text, const std::string &path) {
    tinyxml2::XMLError rc = doc.Parse(text.data(), text.size());
    if (rc != tinyxml2::XML_SUCCESS) {
        const char *msg = doc.ErrorStr();
        throw Error(path + ":" + std::to_string(doc.ErrorLineNum()) +
                    ": XML error: " + (msg ? msg : "unknown"));
    }
}

std::string at(const std::string &path, const XMLElement *e) {
    return path + ":" + std::to_string(e ? e->GetLineNum() : 0) + ": ";
}

std::string text(const XMLElement *e) {
    if (!e) return {};
    const char *t = e->GetText();
    return t ? std::string(iotext::trim(t)) : std::string();
}

const XMLElement *child(const XMLElement *parent, const char *name) {
    return parent ? parent->FirstChildElement(name) : nullptr;
}

namespace {
std::string describe(const XMLElement *e, const std::string &owner) {
    std::string s = "<" + std::string(e->Name()) + ">";
    if (!owner.empty()) s += " of " + owner;
    return s;
}
}  // namespace

bool to_bool(const std::string &path, const XMLElement *e, const std::string &owner) {
    std::string v = iotext::lower(text(e));
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    throw Error(at(path, e) + describe(e, owner) + " must be true or false, got '" + text(e) + "'");
}

double to_double(const std::string &path, const XMLElement *e, const std::string &owner) {
    double x = 0;
    // Parsed in place: a ControlSet has thousands of numbers, each a string copy otherwise.
    const char *t = e ? e->GetText() : nullptr;
    if (t && iotext::parse_double(iotext::trim(t), x)) return x;
    const std::string v = text(e);
    if (!iotext::parse_double(v, x)) {
        throw Error(at(path, e) + describe(e, owner) + " must be a number, got '" + v + "'");
    }
    return x;
}

int to_int(const std::string &path, const XMLElement *e, const std::string &owner) {
    int x = 0;
    std::string v = text(e);
    if (!iotext::parse_int(v, x)) {
        throw Error(at(path, e) + describe(e, owner) + " must be a whole number, got '" + v + "'");
    }
    return x;
}

void read_bool(const std::string &path, const XMLElement *parent, const char *name,
               const std::string &owner, bool &value) {
    if (const XMLElement *e = child(parent, name)) value = to_bool(path, e, owner);
}

void read_double(const std::string &path, const XMLElement *parent, const char *name,
                 const std::string &owner, double &value) {
    if (const XMLElement *e = child(parent, name)) value = to_double(path, e, owner);
}

void read_int(const std::string &path, const XMLElement *parent, const char *name,
              const std::string &owner, int &value) {
    if (const XMLElement *e = child(parent, name)) value = to_int(path, e, owner);
}

void read_string(const XMLElement *parent, const char *name, std::string &value) {
    if (const XMLElement *e = child(parent, name)) value = text(e);
}

}  // namespace sinew::setupxml
