// The PNG half of the image door (libpng's simplified API).
#include <png.h>

#include <algorithm>
#include <cmath>

#include "image_internal.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"

namespace sunlapse::detail {

Image read_png(const std::filesystem::path& path) {
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str()))
        throw Error(path.string() + ": not a readable PNG (" + png.message + ")");
    // A 16-bit file holds display values as an 8-bit one does; libpng's own
    // default takes it for linear light and would gamma-encode it.
    png.flags |= PNG_IMAGE_FLAG_16BIT_sRGB;
    const bool alpha = (png.format & PNG_FORMAT_FLAG_ALPHA) != 0;
    // Grey files are expanded to RGB so callers see one layout.
    const int channels = alpha ? 4 : 3;
    png.format = alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
    std::vector<png_byte> bytes(PNG_IMAGE_SIZE(png));
    if (!png_image_finish_read(&png, nullptr, bytes.data(), 0, nullptr)) {
        std::string message = png.message;
        png_image_free(&png);
        throw Error(path.string() + ": corrupt PNG (" + message + ")");
    }
    Image image(int(png.width), int(png.height), channels);
    std::transform(bytes.begin(), bytes.end(), image.pixels.begin(),
                   [](png_byte b) { return float(b) / 255.0f; });
    return image;
}

void write_png(const std::filesystem::path& path, const Image& image) {
    if (image.channels != 3 && image.channels != 4 && image.channels != 1)
        throw Error(path.string() + ": PNG needs 1, 3 or 4 channels");
    std::vector<png_byte> bytes(image.pixels.size());
    std::transform(image.pixels.begin(), image.pixels.end(), bytes.begin(), [](float v) {
        // NaN maps to 0 rather than to undefined behaviour in the cast.
        const float c = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
        return png_byte(std::lround(c * 255.0f));
    });
    write_atomically(path, [&](const std::filesystem::path& temp) {
        png_image png{};
        png.version = PNG_IMAGE_VERSION;
        png.width = png_uint_32(image.width);
        png.height = png_uint_32(image.height);
        png.format = image.channels == 4   ? PNG_FORMAT_RGBA
                     : image.channels == 3 ? PNG_FORMAT_RGB
                                           : PNG_FORMAT_GRAY;
        if (!png_image_write_to_file(&png, temp.c_str(), 0, bytes.data(), 0, nullptr))
            throw Error(path.string() + ": cannot write PNG (" + png.message + ")");
    });
}

}  // namespace sunlapse::detail
