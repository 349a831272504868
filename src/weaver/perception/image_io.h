#pragma once
/// Saving camera images for inspection (`weaver run --frames DIR`).

#include <cstdint>
#include <string>

namespace weaver::perception {

/// Writes a row-major, top-row-first RGB image as PNG. Returns false if it cannot be written.
bool WriteRgbPng(const std::string& path, const std::uint8_t* rgb, int width, int height);

}  // namespace weaver::perception
