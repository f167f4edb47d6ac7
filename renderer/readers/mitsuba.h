// Mitsuba 3 scenes (.xml): the plugin objects of mitsuba_xml.h mapped onto the renderer's camera,
// materials, geometry and lights with Mitsuba's semantics; what the renderer cannot represent is
// refused with the file, line and plugin (docs/scene-formats.md lists every plugin and parameter).
#pragma once
#include <memory>
#include <string>

#include "renderer/readers/mitsuba_xml.h"
#include "renderer/scene.h"

namespace sph::render::readers {

// Reads a Mitsuba 3 scene; `params` are the command line's -D name=value (they win over the
// file's <default>s). Throws std::runtime_error "file:line: message".
std::shared_ptr<Scene> readMitsubaScene(const std::string& path, const mitsuba::Parameters& params);

}  // namespace sph::render::readers
