#include "samplers/registry.h"

#include <stdexcept>

namespace sph {

#define SPH_METHOD(id, name) const Method& method_##id();
#include "samplers/methods.def"
#undef SPH_METHOD
#define SPH_GENERATOR(id, name) extern const GeneratorInfo info_##id;
#include "samplers/generators.def"
#undef SPH_GENERATOR

std::vector<const Method*> allMethods() {
  return {
#define SPH_METHOD(id, name) &method_##id(),
#include "samplers/methods.def"
#undef SPH_METHOD
  };
}

std::vector<const GeneratorInfo*> allGenerators() {
  return {
#define SPH_GENERATOR(id, name) &info_##id,
#include "samplers/generators.def"
#undef SPH_GENERATOR
  };
}

std::vector<std::string> methodNames() {
  std::vector<std::string> out;
  for (const Method* m : allMethods()) out.emplace_back(m->name());
  return out;
}

std::vector<std::string> generatorNames() {
  std::vector<std::string> out;
  for (const GeneratorInfo* g : allGenerators()) out.emplace_back(g->name);
  return out;
}

std::vector<std::string> paperMethodNames() {
  return {"cosine", "systematic", "stratified", "tri-sep", "quad-sep", "combined-sep"};
}
std::vector<std::string> paperGeneratorNames() { return {"lfg", "mt19937", "drand48", "halton"}; }

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

const Method& findMethod(std::string_view name) {
  for (const Method* m : allMethods())
    if (m->name() == name) return *m;
  throw std::invalid_argument("unknown sampler method '" + std::string(name) + "'; valid: " + joinNames(methodNames()));
}

const GeneratorInfo& findGenerator(std::string_view name) {
  for (const GeneratorInfo* g : allGenerators())
    if (g->name == name) return *g;
  throw std::invalid_argument("unknown generator (rng) '" + std::string(name) + "'; valid: " +
                              joinNames(generatorNames()));
}

std::unique_ptr<Generator> makeGenerator(std::string_view name, uint64_t seed, uint64_t stream) {
  return findGenerator(name).make(seed, stream);
}

}  // namespace sph
