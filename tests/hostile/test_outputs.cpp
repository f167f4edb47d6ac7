// The rule of every tool: no output is written over a file the run reads. For every tool, every
// output option (and every file an output option makes beside or inside it) is aimed at every
// file the run reads (scene, meshes, material libraries, references, variances, checkpoints, paper
// and plot files) - given directly, through a symbolic link and as a hard link of the input - and
// each run must fail naming both, with the input byte for byte as it was.
#include <functional>
#include <map>

#include "tests/hostile/hostile.h"

namespace sph::test::hostile {
namespace {

// Where an output option writes: the file given, a file beside it with another extension (a
// plot's SVG), or a named file inside the folder given (a study's runs.csv).
struct Output {
  enum Kind { File, Beside, Inside };
  Output(std::string s, Kind k = File, std::string n = "") : slot(std::move(s)), kind(k), name(std::move(n)) {}
  std::string slot;  // the option's placeholder in the command
  Kind kind;
  std::string name;  // Beside: the extension written beside; Inside: the file written in the folder
};

struct ToolCase {
  std::string label, exe;
  std::string args;                     // "{slot}" placeholders
  std::map<std::string, std::string> values;  // slot -> default value (a name in the test folder)
  std::vector<std::string> inputs;      // files (names in the test folder) the run reads
  std::vector<Output> outputs;
};

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string substitute(std::string args, const std::map<std::string, std::string>& values, const fs::path& dir) {
  for (const auto& [slot, value] : values) {
    const std::string key = "{" + slot + "}";
    for (size_t at; (at = args.find(key)) != std::string::npos;) {
      const std::string v = value.empty() || value[0] == '/' ? value : (dir / value).string();
      args.replace(at, key.size(), v);
    }
  }
  return args;
}

// The scene of the task's repro: a JSON scene, its OBJ mesh and that mesh's MTL library.
void writeScene(const fs::path& dir) {
  writeBytes(dir / "q.obj", "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nusemtl a\nf 1 2 3 4\n");
  writeBytes(dir / "m.mtl", "newmtl a\nKd 0.5 0.5 0.5\n");
  writeBytes(dir / "s.json",
             "{\"camera\":{\"position\":[0,0,5],\"look_at\":[0,0,0],\"up\":[0,1,0],\"fov\":40},\"image\":{\"width\":8,"
             "\"height\":8},\"meshes\":[{\"file\":\"q.obj\"}],\"lights\":[{\"type\":\"environment\",\"radiance\":1}]}\n");
}

// Images of the scene: a render, its variance, a second render and its variance.
void writeImages(const fs::path& dir) {
  writeScene(dir);
  for (const char* name : {"ref", "t"}) {
    const std::string n(name);
    const ToolRun r = render((dir / "s.json").string() + " --spp 4 --seed " + (n == "ref" ? "1" : "2") + " -o " +
                             (dir / (n + ".exr")).string() + " --variance " + (dir / (n + "-var.exr")).string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
}

std::vector<ToolCase> toolCases() {
  std::vector<ToolCase> c;
  c.push_back({"render", SPH_RENDER_EXE,
               "{scene} --spp 1 -o {o} --preview {preview} --variance {variance} --reference {reference} --checkpoint {checkpoint}",
               {{"scene", "s.json"}, {"o", "o.exr"}, {"preview", "p.png"}, {"variance", "v.exr"}, {"reference", "ref.exr"},
                {"checkpoint", "c.ckpt"}},
               {"s.json", "q.obj", "m.mtl", "ref.exr"},
               {{"o"}, {"preview"}, {"variance"}, {"checkpoint"}}});
  c.push_back({"render --debug-pixel", SPH_RENDER_EXE,
               "{scene} --spp 2 --pixel-sample center --debug-pixel 4,4 --dump-directions {dump}",
               {{"scene", "s.json"}, {"dump", "d.csv"}},
               {"s.json", "q.obj", "m.mtl"},
               {{"dump"}}});
#ifdef SPH_CONVERGENCE_EXE
  c.push_back({"convergence", SPH_CONVERGENCE_EXE,
               "{scene} --samplers cosine --rngs halton --spp 1 --seeds 1 --reference {reference} --reference-variance "
               "{refvar} --no-plots --out {out}",
               {{"scene", "s.json"}, {"reference", "ref.exr"}, {"refvar", "ref-var.exr"}, {"out", "study"}},
               {"s.json", "q.obj", "m.mtl", "ref.exr", "ref-var.exr"},
               {{"out", Output::Inside, "runs.csv"},
                {"out", Output::Inside, "summary.csv"},
                {"out", Output::Inside, "report.md"},
                {"out", Output::Inside, "invocations.log"}}});
#endif
#ifdef SPH_DISCREPANCY_EXE
  c.push_back({"discrepancy table", SPH_DISCREPANCY_EXE,
               "table --compare-paper --methods cosine --rngs halton --n-min 96 --n-max 96 --paper-csv {paper} --csv {csv} "
               "--report {report} --plot {plot} --plot-script {script}",
               {{"paper", "paper.csv"}, {"csv", "t.csv"}, {"report", "r.md"}, {"plot", "pl.png"}, {"script", "plot.py"}},
               {"paper.csv", "plot.py"},
               {{"csv"}, {"report"}, {"plot"}, {"plot", Output::Beside, ".svg"}}});
#endif
#ifdef SPH_QUADRATURE_EXE
  c.push_back({"quadrature study", SPH_QUADRATURE_EXE,
               "study --methods cosine --rngs halton --n-min 96 --n-max 96 --domains hemisphere --csv {csv} --plot-script "
               "{script}",
               {{"csv", "q.csv"}, {"script", "plot.py"}},
               {"plot.py"},
               {{"csv"}}});
#endif
#ifdef SPH_IMGCHECK_EXE
  c.push_back({"imgcheck", SPH_IMGCHECK_EXE,
               "{test} --reference {reference} --variance {variance} --test-variance {tvar} --heatmap {heat}",
               {{"test", "t.exr"}, {"reference", "ref.exr"}, {"variance", "ref-var.exr"}, {"tvar", "t-var.exr"},
                {"heat", "h.png"}},
               {"t.exr", "ref.exr", "ref-var.exr", "t-var.exr"},
               {{"heat"}}});
#endif
  return c;
}

// How an output is aimed at an input.
enum class Aim { Direct, Symlink, Hardlink };
const char* toString(Aim a) { return a == Aim::Direct ? "directly" : a == Aim::Symlink ? "by a symlink" : "by a hard link"; }

// The command-line value of the output slot that makes the run write `input`, or "" if this aim
// does not apply (an output inside a folder cannot be given directly).
std::string aimAt(const Output& o, const std::string& defaultValue, const fs::path& dir, const std::string& input, Aim aim,
                  int n) {
  const fs::path target = dir / input;
  if (o.kind == Output::Inside) {
    if (aim == Aim::Direct) return "";
    const fs::path folder = dir / ("out" + std::to_string(n));
    fs::create_directories(folder);
    const fs::path file = folder / o.name;
    aim == Aim::Symlink ? fs::create_symlink(target, file) : fs::create_hard_link(target, file);
    return folder.string();
  }
  // The alias keeps the extension the option expects, so only the rule can refuse it.
  const std::string ext = fs::path(defaultValue).extension().string();
  const fs::path alias = dir / ("alias" + std::to_string(n) + ext);
  if (o.kind == Output::Beside) {
    const fs::path beside = fs::path(alias).replace_extension(o.name);
    if (aim == Aim::Direct) return "";
    aim == Aim::Symlink ? fs::create_symlink(target, beside) : fs::create_hard_link(target, beside);
    return alias.string();
  }
  if (aim == Aim::Direct) return target.string();
  aim == Aim::Symlink ? fs::create_symlink(target, alias) : fs::create_hard_link(target, alias);
  return alias.string();
}

TEST(OutputOverInput, EveryOutputOfEveryToolAgainstEveryInput) {
  TempDir d;
  writeImages(d.path());
  writeBytes(d / "paper.csv", readAll(sourcePath("data/paper/figure2-discrepancy.csv")));
  writeBytes(d / "plot.py", readAll(sourcePath("tools/plot_discrepancy.py")));
  int n = 0, runs = 0;
  for (const ToolCase& tc : toolCases()) {
    for (const Output& o : tc.outputs)
      for (const std::string& input : tc.inputs)
        for (Aim aim : {Aim::Direct, Aim::Symlink, Aim::Hardlink}) {
          std::map<std::string, std::string> values = tc.values;
          const std::string v = aimAt(o, values.at(o.slot), d.path(), input, aim, ++n);
          if (v.empty()) continue;
          values[o.slot] = v;
          const std::string before = readAll(d / input);
          const ToolRun r = runArgs(splitArgs(tc.exe, substitute(tc.args, values, d.path())));
          ++runs;
          const std::string what = tc.label + ": " + o.slot + (o.kind == Output::File ? "" : " (" + o.name + ")") +
                                   " aimed " + toString(aim) + " at the input " + input;
          EXPECT_EQ(r.signal, 0) << what << "\n" << r.out;
          EXPECT_NE(r.status, 0) << what << "\n" << r.out;
          // Given directly, an output may be refused earlier for its extension (-o q.obj); an alias
          // keeps the extension, so only the rule can refuse it.
          if (aim != Aim::Direct) {
            EXPECT_TRUE(has(r.out, "an output never overwrites an input")) << what << "\n" << r.out;
          }
          EXPECT_EQ(readAll(d / input), before) << what << ": the input changed";
        }
  }
  EXPECT_GT(runs, 100);
}

// The same rule among the outputs of one run: no two may be one file (render's four, the
// checkpoint among them, which a run both reads and rewrites).
TEST(OutputOverInput, NoTwoOutputsOfARenderAreOneFile) {
  TempDir d;
  writeScene(d.path());
  const std::vector<std::pair<std::string, std::string>> outs{
      {"-o", "a.exr"}, {"--variance", "b.exr"}, {"--preview", "c.png"}, {"--checkpoint", "e.ckpt"}};
  for (size_t i = 0; i < outs.size(); ++i)
    for (size_t j = 0; j < outs.size(); ++j) {
      if (i == j) continue;
      std::string args = (d / "s.json").string() + " --spp 1";
      for (size_t k = 0; k < outs.size(); ++k)
        if (k != i) args += " " + outs[k].first + " " + (d / outs[k].second).string();
      // Output i written over output j, through a symlink that keeps i's extension.
      const fs::path alias = d / ("alias" + std::to_string(i) + std::to_string(j) + fs::path(outs[i].second).extension().string());
      fs::create_symlink(d / outs[j].second, alias);
      args += " " + outs[i].first + " " + alias.string();
      const ToolRun r = render(args);
      EXPECT_NE(r.status, 0) << outs[i].first << " over " << outs[j].first << "\n" << r.out;
      EXPECT_TRUE(has(r.out, "give each output its own file")) << r.out;
      EXPECT_FALSE(fs::exists(d / outs[j].second)) << outs[i].first << " over " << outs[j].first;
    }
}

// A checkpoint that is not one (here an EXR) is refused without echoing its bytes.
TEST(OutputOverInput, ForeignCheckpointIsNamedWithoutRawBytes) {
  TempDir d;
  writeImages(d.path());
  const ToolRun r = render((d / "s.json").string() + " --spp 1 -o " + (d / "o.exr").string() + " --checkpoint " +
                           (d / "ref.exr").string());
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "not a render checkpoint (first line 'v/1\\x01")) << r.out;
  for (char c : r.out) EXPECT_TRUE(c == '\n' || (c >= 0x20 && c < 0x7f)) << "raw byte " << int(c) << " in: " << r.out;
}

}  // namespace
}  // namespace sph::test::hostile
