// `samplers`: lists the registry (methods with their cells/slots and valid set sizes, generators
// with period, state and seeding), so users can see what --sampler and --rng accept.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "samplers/registry.h"

int main(int argc, char** argv) {
  using namespace sph;
  // `samplers [list] [--markdown]`
  bool markdown = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--markdown") == 0) {
      markdown = true;
    } else if (std::strcmp(argv[i], "list") != 0) {
      const bool help = std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0;
      std::fprintf(help ? stdout : stderr,
                   "%susage: samplers [list] [--markdown]\n  lists sampler methods (--sampler) and generators (--rng)\n",
                   help ? "" : ("samplers: unknown argument '" + std::string(argv[i]) + "'\n").c_str());
      return help ? 0 : 2;
    }
  }
  if (markdown) {
    std::printf("| method | cells (sphere / hemisphere) | slots at N=96 | valid N (sphere) | uniform | summary |\n");
    std::printf("|---|---|---|---|---|---|\n");
  } else {
    std::printf("methods (--sampler):\n");
  }
  for (const Method* m : allMethods()) {
    const int cs = m->cells(Domain::Sphere, 96), ch = m->cells(Domain::Hemisphere, 96);
    if (markdown)
      std::printf("| `%s` | %d / %d | %d / %d | %s | %s | %s |\n", std::string(m->name()).c_str(), cs, ch,
                  m->slots(Domain::Sphere, 96), m->slots(Domain::Hemisphere, 96),
                  m->validSizes(Domain::Sphere).c_str(), m->uniform() ? "yes" : "no",
                  std::string(m->summary()).c_str());
    else
      std::printf("  %-20s cells %3d/%-3d %s\n  %-20s %s\n", std::string(m->name()).c_str(), cs, ch,
                  m->uniform() ? "uniform" : "non-uniform", "", std::string(m->summary()).c_str());
  }
  if (markdown) {
    std::printf("\n| generator | kind | period, state, seeding |\n|---|---|---|\n");
  } else {
    std::printf("\ngenerators (--rng):\n");
  }
  for (const GeneratorInfo* g : allGenerators()) {
    if (markdown)
      std::printf("| `%s` | %s | %s |\n", std::string(g->name).c_str(), g->quasiRandom ? "quasi-random" : "pseudo-random",
                  std::string(g->summary).c_str());
    else
      std::printf("  %-12s %s\n", std::string(g->name).c_str(), std::string(g->summary).c_str());
  }
  return 0;
}
