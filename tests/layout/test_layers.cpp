// The layers of the source tree point one way:
//   common <- samplers <- discrepancy, image <- renderer <- mpi <- tools
// A library folder includes only its own folder and the layers below it (discrepancy and image are
// siblings and do not include each other); tools/ may include every library, and the folders inside
// tools/ include each other without a cycle. Every quoted include names its folder from the root
// ("renderer/scene.h"), so no two headers are reached by the same name. The test code of each folder
// tests/F/ sits in one namespace, sph::test::F (file-local functions in an anonymous one inside it), so
// a reader knows a test's component from its namespace and two folders' local functions never collide.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace sph::test::layout {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, int>& layers() {
  static const std::map<std::string, int> l = {{"common", 0},   {"samplers", 1}, {"discrepancy", 2}, {"image", 2},
                                               {"renderer", 3}, {"mpi", 4},      {"tools", 5}};
  return l;
}

struct Include {
  std::string from, to;  // paths relative to the root
  int line = 0;
};

// Headers made at build time (embedded web assets, the code identity of the images).
bool generated(const std::string& inc) { return inc == "web_assets.h" || inc == "image_code_id.h"; }

std::vector<Include> readIncludes(const fs::path& root) {
  static const std::regex re(R"(^\s*#\s*include\s+\"([^\"]+)\")");
  std::vector<Include> out;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name.rfind("build", 0) == 0 || name == ".git" || name == "node_modules")) {
      it.disable_recursion_pending();
      continue;
    }
    const std::string ext = it->path().extension().string();
    if (!it->is_regular_file() || (ext != ".cpp" && ext != ".h")) continue;
    std::ifstream in(it->path());
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::smatch m;
      if (std::regex_search(line, m, re))
        out.push_back({fs::relative(it->path(), root).generic_string(), m[1].str(), n});
    }
  }
  return out;
}

std::string head(const std::string& p, int parts) {
  size_t pos = 0;
  for (int i = 0; i < parts; ++i) {
    pos = p.find('/', pos);
    if (pos == std::string::npos) return "";
    ++pos;
  }
  return p.substr(0, pos - 1);
}

// Every breach of the rules, one line each ("file:line: includes X: why").
std::vector<std::string> violations(const fs::path& root) {
  std::vector<std::string> bad;
  std::map<std::string, std::set<std::string>> toolEdges;
  for (const Include& inc : readIncludes(root)) {
    const std::string where = inc.from + ":" + std::to_string(inc.line) + ": includes \"" + inc.to + "\": ";
    if (generated(inc.to)) continue;
    if (!fs::exists(root / inc.to)) {
      bad.push_back(where + "not a path from the root (name the folder)");
      continue;
    }
    const std::string a = head(inc.from, 1), b = head(inc.to, 1);
    const auto la = layers().find(a), lb = layers().find(b);
    if (la == layers().end() || lb == layers().end()) continue;  // tests, bench, fuzz use every layer
    if (lb->second > la->second) bad.push_back(where + b + "/ is a layer above " + a + "/");
    else if (lb->second == la->second && a != b) bad.push_back(where + a + "/ and " + b + "/ are siblings");
    if (a == "tools" && b == "tools") {
      const std::string ta = head(inc.from, 2), tb = head(inc.to, 2);
      if (!ta.empty() && !tb.empty() && ta != tb) toolEdges[ta].insert(tb);
    }
  }
  // A cycle among the tool folders (depth-first search with colours).
  std::map<std::string, int> colour;
  std::function<void(const std::string&, std::vector<std::string>&)> visit = [&](const std::string& n,
                                                                               std::vector<std::string>& stack) {
    colour[n] = 1;
    stack.push_back(n);
    for (const std::string& m : toolEdges[n]) {
      if (colour[m] == 1) {
        std::string cyc;
        for (const std::string& s : stack) cyc += s + " -> ";
        bad.push_back("include cycle: " + cyc + m);
      } else if (colour[m] == 0) {
        visit(m, stack);
      }
    }
    stack.pop_back();
    colour[n] = 2;
  };
  std::vector<std::string> stack;
  for (const auto& [n, _] : toolEdges)
    if (colour[n] == 0) visit(n, stack);
  return bad;
}

// Test files whose code is not in their folder's namespace, one line each ("file:line: why"): every
// named namespace a file of tests/F/ opens is sph::test::F, and no code sits outside it (only
// comments, blank lines and preprocessor lines do). Line-based: the project writes a namespace's
// opening and its closing comment alone on a line at column 0.
std::vector<std::string> namespaceViolations(const fs::path& root) {
  static const std::regex open(R"(^namespace ([A-Za-z_][\w:]*) \{)"), close(R"(^\}\s*// namespace ([\w:]+))");
  std::vector<std::string> bad;
  if (!fs::is_directory(root / "tests")) return bad;
  for (auto it = fs::recursive_directory_iterator(root / "tests"); it != fs::recursive_directory_iterator(); ++it) {
    const std::string ext = it->path().extension().string();
    if (!it->is_regular_file() || (ext != ".cpp" && ext != ".h")) continue;
    const std::string rel = fs::relative(it->path(), root).generic_string();
    const std::string dir = head(rel, 2);  // tests/F
    if (dir.empty()) continue;              // a file directly in tests/ belongs to no folder
    const std::string folder = dir.substr(std::string("tests/").size());
    const std::string want = "sph::test::" + folder;
    std::ifstream in(it->path());
    std::string line;
    int n = 0, depth = 0;
    bool opened = false, outside = false;
    while (std::getline(in, line)) {
      ++n;
      std::smatch m;
      const std::string where = rel + ":" + std::to_string(n) + ": ";
      if (std::regex_search(line, m, open)) {
        if (m[1].str() == want) ++depth, opened = true;
        else bad.push_back(where + "namespace " + m[1].str() + " (the folder's namespace is " + want + ")");
      } else if (std::regex_search(line, m, close) && m[1].str() == want) {
        --depth;
      } else if (depth == 0 && !outside) {
        const size_t c = line.find_first_not_of(" \t");
        const bool code = c != std::string::npos && line[c] != '#' && line.compare(c, 2, "//") != 0 &&
                          line.compare(c, 2, "/*") != 0 && line[c] != '*';
        if (code) bad.push_back(where + "code outside namespace " + want), outside = true;
      }
    }
    if (!opened) bad.push_back(rel + ": lacks namespace " + want);
  }
  return bad;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

TEST(Layers, SourceTreeIncludesPointOneWay) {
  const std::vector<std::string> bad = violations(SPH_SOURCE_DIR);
  EXPECT_TRUE(bad.empty()) << joined(bad);
}

TEST(Layers, TestCodeSitsInItsFolderNamespace) {
  const std::vector<std::string> bad = namespaceViolations(SPH_SOURCE_DIR);
  EXPECT_TRUE(bad.empty()) << joined(bad);
}

// The checker itself, on a small tree with one breach of each kind.
class LayersChecker : public ::testing::Test {
 protected:
  fs::path root = fs::temp_directory_path() / ("sph-layers-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  void SetUp() override { fs::remove_all(root); }
  void TearDown() override { fs::remove_all(root); }
  void write(const std::string& rel, const std::string& text) {
    fs::create_directories((root / rel).parent_path());
    std::ofstream(root / rel) << text;
  }
};

TEST_F(LayersChecker, AcceptsDownwardIncludes) {
  write("common/a.h", "#pragma once\n");
  write("samplers/b.h", "#include \"common/a.h\"\n");
  write("renderer/c.cpp", "#include \"samplers/b.h\"\n#include \"common/a.h\"\n");
  write("tools/x/m.cpp", "#include \"renderer/c.cpp\"\n#include \"tools/y/n.h\"\n");
  write("tools/y/n.h", "#include \"common/a.h\"\n");
  EXPECT_TRUE(violations(root).empty()) << joined(violations(root));
}

TEST_F(LayersChecker, FlagsUpwardSiblingShortAndCyclicIncludes) {
  write("common/a.h", "#include \"renderer/c.h\"\n");          // upward
  write("renderer/c.h", "#include \"mpi/d.h\"\n");             // upward
  write("mpi/d.h", "#pragma once\n");
  write("image/e.h", "#include \"discrepancy/f.h\"\n");        // siblings
  write("discrepancy/f.h", "#include \"f2.h\"\n");             // not named from the root
  write("discrepancy/f2.h", "#pragma once\n");
  write("tools/x/m.cpp", "#include \"tools/y/n.h\"\n");
  write("tools/y/n.h", "#include \"tools/x/m.h\"\n");          // cycle x -> y -> x
  write("tools/x/m.h", "#pragma once\n");
  const std::string all = joined(violations(root));
  EXPECT_NE(all.find("common/a.h:1"), std::string::npos) << all;
  EXPECT_NE(all.find("renderer/c.h:1"), std::string::npos) << all;
  EXPECT_NE(all.find("are siblings"), std::string::npos) << all;
  EXPECT_NE(all.find("name the folder"), std::string::npos) << all;
  EXPECT_NE(all.find("include cycle: tools/x -> tools/y -> tools/x"), std::string::npos) << all;
  EXPECT_EQ(violations(root).size(), 5u) << all;
}

TEST_F(LayersChecker, AcceptsTestCodeInItsFolderNamespace) {
  write("tests/alpha/a.h",
        "// a\n#pragma once\nnamespace sph::test::alpha {\nint f();\n}  // namespace sph::test::alpha\n");
  write("tests/alpha/a.cpp",
        "#include \"tests/alpha/a.h\"\nnamespace sph::test::alpha {\nnamespace {\nint g() { return 1; }\n"
        "}  // namespace\nint f() { return g(); }\n}  // namespace sph::test::alpha\n");
  EXPECT_TRUE(namespaceViolations(root).empty()) << joined(namespaceViolations(root));
}

TEST_F(LayersChecker, FlagsTestCodeOutsideItsFolderNamespace) {
  // Another namespace; none at all; code after the folder's namespace closes.
  write("tests/alpha/wrong.cpp", "namespace sph::render {\nint f();\n}  // namespace sph::render\n");
  write("tests/alpha/global.cpp", "#include <vector>\nnamespace {\nint g();\n}  // namespace\n");
  write("tests/alpha/after.cpp", "namespace sph::test::alpha {\n}  // namespace sph::test::alpha\nint h();\n");
  const std::string all = joined(namespaceViolations(root));
  EXPECT_NE(all.find("tests/alpha/wrong.cpp:1: namespace sph::render (the folder's namespace is sph::test::alpha)"),
            std::string::npos) << all;
  EXPECT_NE(all.find("tests/alpha/global.cpp:2: code outside namespace sph::test::alpha"), std::string::npos) << all;
  EXPECT_NE(all.find("tests/alpha/global.cpp: lacks namespace sph::test::alpha"), std::string::npos) << all;
  EXPECT_NE(all.find("tests/alpha/wrong.cpp: lacks namespace sph::test::alpha"), std::string::npos) << all;
  EXPECT_NE(all.find("tests/alpha/after.cpp:3: code outside namespace sph::test::alpha"), std::string::npos) << all;
  EXPECT_EQ(namespaceViolations(root).size(), 6u) << all;  // wrong.cpp: the namespace, its code, none of its own
}

}  // namespace
}  // namespace sph::test::layout
