// The edges of the C ABI: double frees and calls on freed handles answered with the documented
// statuses (no freed memory is read: run under ASan by the integrator), a latched FATAL, the
// version macros and check, and the load options and output groups that sinew.h documents
// against those the library accepts.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "abi/abi_internal.h"
#include "sinew/sinew.h"
#include "test_support.h"

namespace {

using sinew::test::source_path;

struct Loaded {
    sinew_model *model = nullptr;
    sinew_instance *inst = nullptr;
    std::vector<double> x, u, xdot, y;
    explicit Loaded(const char *options = nullptr) {
        char err[1024] = "";
        EXPECT_EQ(sinew_model_load_ex(source_path("models/arm26.osim").c_str(), options, &model,
                                      err, sizeof err),
                  SINEW_OK)
            << err;
        if (!model) return;
        EXPECT_EQ(sinew_instance_new(model, &inst), SINEW_OK);
        x.assign(sinew_num_states(model), 0.0);
        xdot.assign(x.size(), 0.0);
        u.assign(sinew_num_inputs(model), 0.1);
        y.assign(sinew_num_outputs(model), 0.0);
        if (inst) {
            EXPECT_EQ(sinew_initial_states(inst, 0.0, x.data()), SINEW_OK);
        }
    }
    ~Loaded() {
        sinew_instance_free(inst);
        sinew_model_free(model);
    }
};

// Every instance call, each with its status.
std::vector<std::pair<std::string, sinew_status>> instance_calls(sinew_instance *s, Loaded &a) {
    return {
        {"sinew_initial_states", sinew_initial_states(s, 0.0, a.x.data())},
        {"sinew_equilibrate", sinew_equilibrate(s, 0.0, a.x.data(), a.u.data())},
        {"sinew_derivatives", sinew_derivatives(s, 0.0, a.x.data(), a.u.data(), a.xdot.data())},
        {"sinew_outputs", sinew_outputs(s, 0.0, a.x.data(), a.u.data(), a.y.data())},
        {"sinew_project", sinew_project(s, 0.0, a.x.data(), 1e-10)},
        {"sinew_project_ex", sinew_project_ex(s, 0.0, a.x.data(), 1e-10, 1e-10)},
        {"sinew_derivatives, null xdot",
         sinew_derivatives(s, 0.0, a.x.data(), a.u.data(), nullptr)},
    };
}

std::string text_of(const std::string &path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// The comment above sinew_model_load_ex in the header.
std::string load_ex_documentation() {
    const std::string header = text_of(source_path("include/sinew/sinew.h"));
    const size_t end = header.find("SINEW_API sinew_status sinew_model_load_ex");
    const size_t begin = header.rfind("/*", end);
    return end == std::string::npos || begin == std::string::npos
               ? ""
               : header.substr(begin, end - begin);
}

}  // namespace

TEST(AbiEdges, DoubleFreeIsANoOp) {
    Loaded a;
    ASSERT_NE(a.inst, nullptr);
    sinew_instance_free(a.inst);
    sinew_instance_free(a.inst);  // the registry no longer has it: nothing happens
    sinew_model_free(a.model);
    sinew_model_free(a.model);
    // A new load after the frees works (the allocator may reuse the addresses).
    Loaded b;
    EXPECT_EQ(sinew_derivatives(b.inst, 0.0, b.x.data(), b.u.data(), b.xdot.data()), SINEW_OK);
    a.inst = nullptr;
    a.model = nullptr;
}

TEST(AbiEdges, CallsOnAFreedInstanceReturnFatal) {
    Loaded a;
    ASSERT_NE(a.inst, nullptr);
    sinew_instance *freed = a.inst;
    sinew_instance_free(freed);
    a.inst = nullptr;
    int checked = 0;
    for (const auto &[call, status] : instance_calls(freed, a)) {
        EXPECT_EQ(status, SINEW_FATAL) << call << " on a freed instance";
        ++checked;
    }
    EXPECT_EQ(checked, 7);
    EXPECT_STREQ(sinew_last_error(freed), "invalid or freed instance");
    EXPECT_EQ(sinew_num_derivative_calls(freed), -1);
}

TEST(AbiEdges, CallsOnAFreedModelAnswerAsForANullModel) {
    char err[512] = "";
    sinew_model *m = nullptr;
    ASSERT_EQ(sinew_model_load(source_path("models/pendulum.osim").c_str(), &m, err, sizeof err),
              SINEW_OK)
        << err;
    ASSERT_EQ(sinew_num_states(m), 2);
    sinew_model_free(m);
    EXPECT_EQ(sinew_num_states(m), -1);
    EXPECT_EQ(sinew_num_inputs(m), -1);
    EXPECT_EQ(sinew_num_outputs(m), -1);
    EXPECT_EQ(sinew_num_constraints(m), -1);
    EXPECT_EQ(sinew_output_feedthrough(m), -1);
    EXPECT_EQ(sinew_state_name(m, 0), nullptr);
    EXPECT_EQ(sinew_state_index(m, "pin"), -1);
    sinew_instance *s = reinterpret_cast<sinew_instance *>(&s);  // must be overwritten
    EXPECT_EQ(sinew_instance_new(m, &s), SINEW_ERROR);
    EXPECT_EQ(s, nullptr);
}

TEST(AbiEdges, AModelIsNotTakenForAnInstance) {
    Loaded a;
    ASSERT_NE(a.model, nullptr);
    auto *wrong = reinterpret_cast<sinew_instance *>(a.model);
    EXPECT_EQ(sinew_derivatives(wrong, 0.0, a.x.data(), a.u.data(), a.xdot.data()), SINEW_FATAL);
    EXPECT_STREQ(sinew_last_error(wrong), "invalid or freed instance");
    sinew_instance_free(wrong);  // not an instance: ignored, the model stays usable
    EXPECT_EQ(sinew_num_states(a.model), 16);
}

TEST(AbiEdges, FatalIsLatched) {
    Loaded a;
    ASSERT_NE(a.inst, nullptr);
    ASSERT_EQ(sinew_derivatives(a.inst, 0.0, a.x.data(), a.u.data(), a.xdot.data()), SINEW_OK);
    const long calls = sinew_num_derivative_calls(a.inst);
    // A fatal failure inside a call, as the ABI records one (e.g. a non-standard exception).
    ASSERT_EQ(sinew::abi::latch_fatal(a.inst, "the first fatal failure"), SINEW_FATAL);
    int checked = 0;
    for (int round = 0; round < 2; ++round) {
        for (const auto &[call, status] : instance_calls(a.inst, a)) {
            EXPECT_EQ(status, SINEW_FATAL) << call << " after FATAL";
            EXPECT_STREQ(sinew_last_error(a.inst), "the first fatal failure") << call;
            ++checked;
        }
    }
    EXPECT_EQ(checked, 14);
    EXPECT_EQ(sinew_num_derivative_calls(a.inst), calls) << "a latched instance evaluated";
}

TEST(AbiEdges, VersionMacrosMatchTheLibrary) {
    char expected[64];
    std::snprintf(expected, sizeof expected, "%d.%d.%d", SINEW_VERSION_MAJOR, SINEW_VERSION_MINOR,
                  SINEW_VERSION_PATCH);
    EXPECT_STREQ(sinew_version(), expected);
    EXPECT_EQ(sinew_check_version(SINEW_VERSION_MAJOR, SINEW_VERSION_MINOR), 1);
    EXPECT_EQ(sinew_check_version(SINEW_VERSION_MAJOR, 0), 1);
    EXPECT_EQ(sinew_check_version(SINEW_VERSION_MAJOR, SINEW_VERSION_MINOR + 1), 0);
    EXPECT_EQ(sinew_check_version(SINEW_VERSION_MAJOR + 1, 0), 0);
    EXPECT_EQ(sinew_check_version(SINEW_VERSION_MAJOR - 1, SINEW_VERSION_MINOR), 0);
    EXPECT_EQ(sinew_check_version(SINEW_VERSION_MAJOR, -1), 0);
}

// Every key the parser knows (its own list, from the error for an unknown key) is documented
// as "key=" at sinew_model_load_ex, and every documented key is known.
TEST(AbiEdges, EveryLoadOptionIsDocumented) {
    const std::string doc = load_ex_documentation();
    ASSERT_FALSE(doc.empty()) << "no comment above sinew_model_load_ex";
    char err[1024] = "";
    sinew_model *m = nullptr;
    ASSERT_EQ(sinew_model_load_ex(source_path("models/pendulum.osim").c_str(), "no_such_key=1", &m,
                                  err, sizeof err),
              SINEW_ERROR);
    std::smatch known;
    const std::string message = err;
    ASSERT_TRUE(std::regex_search(message, known, std::regex("\\(known: ([a-z_, ]+)\\)"))) << err;
    std::set<std::string> parser_keys, documented_keys;
    std::stringstream list(known[1].str());
    for (std::string key; std::getline(list, key, ',');)
        parser_keys.insert(key.substr(key.find_first_not_of(' ')));
    const std::regex documented("\\n \\*   ([a-z_]+)=");
    for (auto it = std::sregex_iterator(doc.begin(), doc.end(), documented);
         it != std::sregex_iterator(); ++it)
        documented_keys.insert((*it)[1].str());
    EXPECT_GE(parser_keys.size(), 9u);
    EXPECT_EQ(documented_keys, parser_keys);
}

// Every documented output group selects at least one output of arm26, and a name that is no
// group is refused.
TEST(AbiEdges, EveryDocumentedOutputGroupLoads) {
    const std::string doc = load_ex_documentation();
    const std::regex group("\\n \\* {33}([a-z_]+) ");
    int checked = 0;
    for (auto it = std::sregex_iterator(doc.begin(), doc.end(), group);
         it != std::sregex_iterator(); ++it) {
        const std::string options = "outputs=" + (*it)[1].str();
        Loaded a(options.c_str());
        ASSERT_NE(a.model, nullptr) << options;
        EXPECT_GT(sinew_num_outputs(a.model), 0) << options;
        if (a.inst && !a.y.empty()) {
            EXPECT_LE(sinew_outputs(a.inst, 0.0, a.x.data(), a.u.data(), a.y.data()), SINEW_WARNING)
                << options;
        }
        ++checked;
    }
    EXPECT_EQ(checked, 8) << "documented groups found";
    sinew_model *m = nullptr;
    char err[512] = "";
    EXPECT_EQ(sinew_model_load_ex(source_path("models/arm26.osim").c_str(), "outputs=no_group", &m,
                                  err, sizeof err),
              SINEW_ERROR);
}

// Threads creating, using and freeing instances of one model at once: the registry stays
// consistent (every instance works until freed). Not a use after free: another thread's new
// instance may take a freed address, which is then live again.
TEST(AbiEdges, RegistryUnderThreads) {
    Loaded shared;
    ASSERT_NE(shared.model, nullptr);
    std::vector<int> failures(4, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
        threads.emplace_back([&, t] {
            std::vector<double> x(shared.x.size()), xdot(x.size()), u(shared.u.size(), 0.5);
            for (int k = 0; k < 5; ++k) {
                sinew_instance *s = nullptr;
                if (sinew_instance_new(shared.model, &s) != SINEW_OK ||
                    sinew_initial_states(s, 0.0, x.data()) != SINEW_OK ||
                    sinew_derivatives(s, 0.0, x.data(), u.data(), xdot.data()) != SINEW_OK)
                    ++failures[t];
                sinew_instance_free(s);
            }
        });
    }
    for (auto &th : threads) th.join();
    for (int t = 0; t < 4; ++t) EXPECT_EQ(failures[t], 0) << "thread " << t;
}
