// Float images and the one door to image files (OpenEXR and PNG).
//
// Pixels are interleaved float channels, row 0 at the top, x to the right.
// EXR files hold linear, scene-referred values; PNG files hold 8-bit display
// values, which read_image() returns divided by 255 and otherwise untouched
// (no sRGB decoding: callers decide what the numbers mean). A 16-bit PNG is
// read as display values too, rounded to 8 bits; one whose gAMA, sRGB or
// iCCP chunk says it holds other values (a linear PNG, gAMA 1.0) is
// converted to sRGB display values by libpng.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace sunlapse {

struct Image {
    int width = 0;
    int height = 0;
    int channels = 0;  // 1, 3 (RGB) or 4 (RGBA)
    std::vector<float> pixels;  // width * height * channels, interleaved

    Image() = default;
    Image(int width, int height, int channels, float fill = 0.0f);

    std::size_t pixel_count() const { return std::size_t(width) * std::size_t(height); }
    float& at(int x, int y, int c) {
        return pixels[(std::size_t(y) * width + x) * channels + c];
    }
    float at(int x, int y, int c) const {
        return pixels[(std::size_t(y) * width + x) * channels + c];
    }
    bool same_size(const Image& o) const { return width == o.width && height == o.height; }
};

// A size in messages: "200x150", of anything with a width and a height (an
// Image, a Pack, a Spec), and "200x150 with 3 channels".
std::string size_text(int width, int height);
template <typename Sized>
std::string size_text(const Sized& sized) {
    return size_text(sized.width, sized.height);
}
std::string size_and_channels_text(const Image& image);

// Reads .exr (R, G, B and optional A channels; Y alone is read as grey) or
// .png (8-bit or 16-bit, grey/RGB, with or without alpha). Throws Error naming
// the file on anything unreadable.
Image read_image(const std::filesystem::path& path);

enum class ExrPixelType { Half, Float };

// What storing a value as a half float does to it (OpenEXR's half), so that
// callers can model the pack's quantization exactly.
float half_rounded(float value);
// The IEEE half bits of the value half_rounded() gives (OpenEXR's Imath::half).
std::uint16_t half_bits(float value);
void round_to_half(Image& image);

// Writes an RGB or RGBA EXR (ZIP compressed) through a temporary file that is
// renamed into place, so a reader never sees a half-written file.
void write_exr(const std::filesystem::path& path, const Image& image,
               ExrPixelType type = ExrPixelType::Float);

// Writes an 8-bit PNG of values clamped to [0, 1] (no transfer curve is
// applied: tone-map and encode first). Also written through a temporary.
void write_png(const std::filesystem::path& path, const Image& image);

// Checks an EXR cheaply: readable header, the expected size and RGB channels.
// Returns an empty string when fine, else what is wrong.
std::string check_exr(const std::filesystem::path& path, int expected_width,
                      int expected_height, bool read_pixels = true);

// Multi-part EXR, for the pack. Each part has a name and an image; the file
// header carries typed attributes. Attribute names are plain identifiers.
using ExrAttribute = std::variant<int, std::string, std::vector<float>>;
using ExrAttributes = std::map<std::string, ExrAttribute>;

struct ExrPart {
    std::string name;
    Image image;
};

void write_exr_parts(const std::filesystem::path& path, const std::vector<ExrPart>& parts,
                     const ExrAttributes& attributes, ExrPixelType type = ExrPixelType::Half);

// How write_exr_parts() lays the file out. The defaults are the 4-argument
// overload's: attributes on every part, ZIP at OpenEXR's default level.
struct ExrPartsLayout {
    ExrPixelType type = ExrPixelType::Half;
    // The attributes in the first part's header only. OpenEXR requires only its
    // own shared attributes (displayWindow, pixelAspectRatio, ...) to agree
    // across parts; read_exr_parts() takes the attributes from the first part,
    // so a reader sees the same either way, and a pack's K x T coefficients are
    // not repeated K + 1 times.
    bool attributes_on_first_part_only = false;
    // zlib level of the ZIP compression, 1..9 (lossless at every level; 9 is
    // smallest and slowest); -1: OpenEXR's default.
    int zip_level = -1;
    // Each part as one tile of its whole image instead of scanline blocks of
    // 16 rows: ZIP then compresses the image as one stream, not one per block
    // (3-4 % smaller on a pack's basis). Any OpenEXR reader reads it, the
    // scanline interface included (read_exr_parts() does).
    bool single_tile = false;
};

void write_exr_parts(const std::filesystem::path& path, const std::vector<ExrPart>& parts,
                     const ExrAttributes& attributes, const ExrPartsLayout& layout);

struct ExrPartsFile {
    std::vector<ExrPart> parts;
    ExrAttributes attributes;  // from the first part's header, less OpenEXR's own
};

// Reads every part. Refuses (Error) any part larger than max_pixels_per_part
// before allocating, so a corrupt header cannot ask for gigabytes.
ExrPartsFile read_exr_parts(const std::filesystem::path& path,
                            std::size_t max_pixels_per_part = std::size_t(1) << 26);

}  // namespace sunlapse
