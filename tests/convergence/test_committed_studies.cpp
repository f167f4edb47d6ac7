// The study CSVs committed under docs/convergence still read with this build's store: the run-key
// code field changes with the code, the columns do not, so every file has this store's header and
// every row parses with its key matching its fields.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/files.h"
#include "tools/study/store.h"

namespace sph::test::convergence {
namespace {

namespace fs = std::filesystem;

TEST(CommittedStudies, EveryRunsCsvParsesWithThisStore) {
  const fs::path root = fs::path(SPH_SOURCE_DIR) / "docs" / "convergence";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " is not there";
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().filename() == "runs.csv") files.push_back(e.path());
  ASSERT_FALSE(files.empty()) << "no runs.csv below " << root;
  for (const fs::path& f : files) {
    const sph::conv::RunsCsvText t = sph::conv::parseRunsCsv(sph::readFile(f.string()), f.string());
    EXPECT_TRUE(t.hasHeader && t.headerMatches) << f;
    EXPECT_TRUE(t.malformed.empty()) << f << ": " << (t.malformed.empty() ? "" : t.malformed.front());
    EXPECT_EQ(t.tornLine, 0u) << f;
    EXPECT_FALSE(t.rows.empty()) << f;
  }
}

}  // namespace
}  // namespace sph::test::convergence
