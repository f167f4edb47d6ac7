// The scene files the reader tests write, and the message a scene's load fails with.
#pragma once
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "renderer/render.h"

namespace sph::render::scene_files {

// Writes `text` to dir/name (bytes as given); returns the path.
inline std::string write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name, std::ios::binary) << text;
  return (dir / name).string();
}

// The message loadScene(path) throws, or "" if it loads.
inline std::string errorOf(const std::string& path) {
  try {
    loadScene(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace sph::render::scene_files
