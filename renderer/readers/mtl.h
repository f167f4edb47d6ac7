// MTL material libraries: a line-level validation of what tinyobjloader would accept, and the
// mapping of MTL materials onto the renderer's lobes.
#pragma once
#include <tiny_obj_loader.h>

#include <map>
#include <string>
#include <vector>

#include "renderer/bsdf.h"

namespace sph::render::readers {

// Where each value of each MTL material was given (for messages about the material's rules).
struct MtlSource {
  std::string file;
  int newmtlLine = 0;
  std::map<std::string, int> keyLines;   // statement -> its line
  std::map<std::string, int> keyCounts;  // numeric statement -> how many numbers it gave
};

// Validates one MTL text; adds its material names (as tinyobjloader spells them) to `sources`.
void validateMtl(const std::string& file, const std::string& text, std::vector<std::string>& warnings,
                 std::map<std::string, MtlSource>& sources);

// MTL -> lobes (see mtl.cpp for the mapping); src: where its values were given (null: unknown).
Material fromMtl(const tinyobj::material_t& m, const MtlSource* src);

// The material rules on an MTL material, reported at the line that set the value.
void checkMtlMaterial(const Material& mat, const tinyobj::material_t& m, const MtlSource& src);

}  // namespace sph::render::readers
