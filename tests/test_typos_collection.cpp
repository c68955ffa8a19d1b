// Every model of the reference collection (../shared/reference) that Sinew reads gives no
// unknown-element warning: each name OpenSim defines for the element types Sinew reads is
// known (read, or ignored on purpose). Skipped (77) without the collection.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "io/osim_reader.h"
#include "model/error.h"
#include "test_support.h"

namespace {

std::vector<std::string> reference_models() {
    std::vector<std::string> files;
    const std::filesystem::path root(sinew::test::reference_path(""));
    std::error_code ec;
    for (auto it = std::filesystem::recursive_directory_iterator(root, ec);
         !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
        if (it->path().extension() == ".osim") files.push_back(it->path().string());
    return files;
}

TEST(TyposCollection, RealModelsHaveNoUnknownElements) {
    const std::vector<std::string> files = reference_models();
    ASSERT_GE(files.size(), 10u);
    int read = 0;
    for (const std::string &f : files) {
        SCOPED_TRACE(f);
        try {
            const sinew::ModelSpec spec = sinew::read_osim_file(f, true);
            ++read;
            for (const std::string &w : spec.warnings)
                EXPECT_EQ(w.find("unknown element"), std::string::npos) << w;
        } catch (const sinew::Error &e) {
            // Types Sinew does not read and old document versions fail the read for other
            // reasons; an unknown element must not be among them.
            EXPECT_EQ(std::string(e.what()).find("unknown element"), std::string::npos) << e.what();
        }
    }
    EXPECT_GE(read, 10) << "too few models read to mean anything";
}

}  // namespace

int main(int argc, char **argv) {
    if (!std::filesystem::exists(sinew::test::reference_path("models"))) {
        std::printf("test_typos_collection: needs the reference collection (%s); skipped\n",
                    sinew::test::reference_path("").c_str());
        return 77;
    }
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
