#include "samplers/registry.h"

#include <stdexcept>

namespace sph {

#define SPH_METHOD(id, name) const Method& method_##id();
#include "samplers/methods.def"
#undef SPH_METHOD
#define SPH_GENERATOR(id, name) extern const GeneratorInfo info_##id;
#include "samplers/generators.def"
#undef SPH_GENERATOR

namespace {

// The names in methods.def / generators.def are the registry's keys; each must be the name the
// method or generator reports, checked once when the list is first used.
struct MethodEntry {
  std::string_view name;
  const Method& (*get)();
};
constexpr MethodEntry kMethods[] = {
#define SPH_METHOD(id, name) {name, &method_##id},
#include "samplers/methods.def"
#undef SPH_METHOD
};
struct GeneratorEntry {
  std::string_view name;
  const GeneratorInfo* info;
};
const GeneratorEntry kGenerators[] = {
#define SPH_GENERATOR(id, name) {name, &info_##id},
#include "samplers/generators.def"
#undef SPH_GENERATOR
};

const std::vector<const Method*>& methodList() {
  static const std::vector<const Method*> list = [] {
    std::vector<const Method*> out;
    for (const MethodEntry& e : kMethods) {
      const Method& m = e.get();
      if (m.name() != e.name)
        throw std::logic_error("samplers/methods.def: entry '" + std::string(e.name) + "' is a method named '" +
                               std::string(m.name()) + "'");
      out.push_back(&m);
    }
    return out;
  }();
  return list;
}

const std::vector<const GeneratorInfo*>& generatorList() {
  static const std::vector<const GeneratorInfo*> list = [] {
    std::vector<const GeneratorInfo*> out;
    for (const GeneratorEntry& e : kGenerators) {
      if (e.info->name != e.name)
        throw std::logic_error("samplers/generators.def: entry '" + std::string(e.name) + "' is a generator named '" +
                               std::string(e.info->name) + "'");
      out.push_back(e.info);
    }
    return out;
  }();
  return list;
}

}  // namespace

std::vector<const Method*> allMethods() { return methodList(); }

std::vector<const GeneratorInfo*> allGenerators() { return generatorList(); }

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
  for (const Method* m : methodList())
    if (m->name() == name) return *m;
  throw std::invalid_argument("unknown sampler method '" + std::string(name) + "'; valid: " + joinNames(methodNames()));
}

const GeneratorInfo& findGenerator(std::string_view name) {
  for (const GeneratorInfo* g : generatorList())
    if (g->name == name) return *g;
  throw std::invalid_argument("unknown generator (rng) '" + std::string(name) + "'; valid: " +
                              joinNames(generatorNames()));
}

std::unique_ptr<Generator> makeGenerator(std::string_view name, uint64_t seed, uint64_t stream) {
  return findGenerator(name).make(seed, stream);
}

}  // namespace sph
