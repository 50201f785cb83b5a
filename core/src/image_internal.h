#pragma once

#include <filesystem>

#include "sunlapse/image.h"

namespace sunlapse::detail {

Image read_png(const std::filesystem::path& path);
void write_png(const std::filesystem::path& path, const Image& image);
Image read_exr(const std::filesystem::path& path);

}  // namespace sunlapse::detail
