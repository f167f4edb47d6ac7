// Registry of methods and generators by name. Adding one: write its file and add one line to
// methods.def or generators.def; every parameterized test iterates these lists.
#pragma once
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "samplers/generator.h"
#include "samplers/method.h"

namespace sph {

// Throws std::invalid_argument listing the valid names when `name` is unknown.
const Method& findMethod(std::string_view name);
const GeneratorInfo& findGenerator(std::string_view name);
std::unique_ptr<Generator> makeGenerator(std::string_view name, uint64_t seed, uint64_t stream = 0);

std::vector<const Method*> allMethods();
std::vector<const GeneratorInfo*> allGenerators();
std::vector<std::string> methodNames();
std::vector<std::string> generatorNames();
// The paper's six methods and four generators, in the paper's order (Figure 2).
std::vector<std::string> paperMethodNames();
std::vector<std::string> paperGeneratorNames();

// "a, b, c" — for error messages.
std::string joinNames(const std::vector<std::string>& names);

}  // namespace sph
