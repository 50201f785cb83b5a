// The one door to OpenEXR. Its exceptions become sunlapse::Error here, and its
// inclusive data-window bounds are turned into widths and heights here only.
#include <ImfChannelList.h>
#include <ImfFloatVectorAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfInputPart.h>
#include <ImfIntAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfTiledOutputPart.h>

#include <Imath/half.h>

#include <array>
#include <cmath>
#include <exception>

#include "image_internal.h"
#include "sunlapse/error.h"
#include "sunlapse/files.h"

namespace sunlapse {

namespace fs = std::filesystem;

namespace {

constexpr std::array<const char*, 4> kRgba = {"R", "G", "B", "A"};

struct Extent {
    int x0, y0, width, height;
};

// OpenEXR uses inclusive pixel bounds; adjust to a width and height.
Extent extent_of(const Imf::Header& header) {
    const Imath::Box2i& dw = header.dataWindow();
    return {dw.min.x, dw.min.y, dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1};
}

int channels_in(const Imf::ChannelList& list, bool* grey) {
    *grey = false;
    if (list.findChannel("R") && list.findChannel("G") && list.findChannel("B"))
        return list.findChannel("A") ? 4 : 3;
    if (list.findChannel("Y")) {
        *grey = true;
        return 3;
    }
    return 0;
}

// Points an Imf::FrameBuffer at image's interleaved floats for the given extent.
Imf::FrameBuffer frame_buffer_for(Image& image, const Extent& e, bool grey) {
    Imf::FrameBuffer fb;
    const std::size_t xs = sizeof(float) * image.channels;
    const std::size_t ys = xs * image.width;
    // The base pointer is offset so that data-window coordinates index it.
    char* base = reinterpret_cast<char*>(image.pixels.data()) -
                 std::ptrdiff_t(e.x0) * std::ptrdiff_t(xs) - std::ptrdiff_t(e.y0) * std::ptrdiff_t(ys);
    if (grey) {
        fb.insert("Y", Imf::Slice(Imf::FLOAT, base, xs, ys));
    } else {
        for (int c = 0; c < image.channels; ++c)
            fb.insert(kRgba[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys, 1, 1,
                                           c == 3 ? 1.0 : 0.0));
    }
    return fb;
}

void expand_grey(Image& image) {
    for (std::size_t i = 0; i < image.pixel_count(); ++i)
        image.pixels[i * 3 + 1] = image.pixels[i * 3 + 2] = image.pixels[i * 3];
}

Imf::Header header_for(const Image& image, ExrPixelType type) {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    const Imf::PixelType pt = type == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;
    for (int c = 0; c < image.channels; ++c) header.channels().insert(kRgba[c], Imf::Channel(pt));
    return header;
}

// OpenEXR converts pixel types when reading but not when writing: the frame
// buffer must hold the file's type. Half output therefore goes through a
// converted copy that lives in `halves` for the duration of the write.
Imf::FrameBuffer output_frame_buffer(const Image& image, ExrPixelType type,
                                     std::vector<Imath::half>& halves) {
    if (type == ExrPixelType::Float)
        return frame_buffer_for(const_cast<Image&>(image), {0, 0, image.width, image.height}, false);
    halves.assign(image.pixels.begin(), image.pixels.end());
    Imf::FrameBuffer fb;
    const std::size_t xs = sizeof(Imath::half) * image.channels;
    const std::size_t ys = xs * image.width;
    char* base = reinterpret_cast<char*>(halves.data());
    for (int c = 0; c < image.channels; ++c)
        fb.insert(kRgba[c], Imf::Slice(Imf::HALF, base + c * sizeof(Imath::half), xs, ys));
    return fb;
}

void insert_attributes(Imf::Header& header, const ExrAttributes& attributes) {
    for (const auto& [name, value] : attributes) {
        if (const int* i = std::get_if<int>(&value))
            header.insert(name, Imf::IntAttribute(*i));
        else if (const std::string* s = std::get_if<std::string>(&value))
            header.insert(name, Imf::StringAttribute(*s));
        else
            header.insert(name, Imf::FloatVectorAttribute(std::get<std::vector<float>>(value)));
    }
}

// The header's attributes of the three types ExrAttribute holds, less
// OpenEXR's own: those of other types (the data window, ...) and the
// multi-part ones the writer sets itself from the layout.
ExrAttributes attributes_of(const Imf::Header& header) {
    ExrAttributes result;
    for (auto it = header.begin(); it != header.end(); ++it) {
        const std::string name = it.name();
        if (name == "name" || name == "type" || name == "version" || name == "chunkCount") continue;
        const Imf::Attribute& a = it.attribute();
        if (const auto* i = dynamic_cast<const Imf::IntAttribute*>(&a))
            result[name] = i->value();
        else if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a))
            result[name] = s->value();
        else if (const auto* v = dynamic_cast<const Imf::FloatVectorAttribute*>(&a))
            result[name] = v->value();
    }
    return result;
}

void check_writable(const fs::path& path, const Image& image) {
    if (image.channels != 3 && image.channels != 4)
        throw Error(path.string() + ": EXR output needs 3 or 4 channels, got " +
                    std::to_string(image.channels));
    if (image.width <= 0 || image.height <= 0)
        throw Error(path.string() + ": cannot write an empty image");
}

}  // namespace

float half_rounded(float value) { return float(Imath::half(value)); }

std::uint16_t half_bits(float value) { return Imath::half(value).bits(); }

void round_to_half(Image& image) {
    for (float& v : image.pixels) v = half_rounded(v);
}

std::string size_text(int width, int height) {
    return std::to_string(width) + "x" + std::to_string(height);
}

std::string size_and_channels_text(const Image& image) {
    return size_text(image) + " with " + std::to_string(image.channels) + " channels";
}

Image::Image(int w, int h, int c, float fill)
    : width(w), height(h), channels(c), pixels(std::size_t(w) * std::size_t(h) * c, fill) {}

namespace detail {

Image read_exr(const fs::path& path) {
    try {
        Imf::InputFile file(path.c_str());
        const Extent e = extent_of(file.header());
        bool grey = false;
        const int channels = channels_in(file.header().channels(), &grey);
        if (channels == 0) throw Error(path.string() + ": EXR has no R, G, B (or Y) channels");
        Image image(e.width, e.height, channels);
        file.setFrameBuffer(frame_buffer_for(image, e, grey));
        file.readPixels(e.y0, e.y0 + e.height - 1);
        if (grey) expand_grey(image);
        return image;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& ex) {
        throw Error(path.string() + ": unreadable EXR (" + ex.what() + ")");
    }
}

}  // namespace detail

Image read_image(const fs::path& path) {
    if (!fs::exists(path)) throw Error(path.string() + ": no such file");
    if (fs::is_directory(path)) throw Error(path.string() + ": is a folder, not an image");
    const std::string ext = lower_extension(path);
    if (ext == ".exr") return detail::read_exr(path);
    if (ext == ".png") return detail::read_png(path);
    throw Error(path.string() + ": unknown image format '" + ext + "' (expected .exr or .png)");
}

void write_png(const fs::path& path, const Image& image) { detail::write_png(path, image); }

void write_exr(const fs::path& path, const Image& image, ExrPixelType type) {
    check_writable(path, image);
    write_atomically(path, [&](const fs::path& temp) {
        try {
            Imf::OutputFile file(temp.c_str(), header_for(image, type));
            std::vector<Imath::half> halves;
            file.setFrameBuffer(output_frame_buffer(image, type, halves));
            file.writePixels(image.height);
        } catch (const std::exception& ex) {
            throw Error(path.string() + ": cannot write EXR (" + ex.what() + ")");
        }
    });
}

std::string check_exr(const fs::path& path, int expected_width, int expected_height,
                      bool read_pixels) {
    if (!fs::exists(path)) return "missing";
    try {
        Imf::InputFile file(path.c_str());
        const Extent e = extent_of(file.header());
        if (e.width != expected_width || e.height != expected_height)
            return "size " + size_text(e) + ", expected " +
                   size_text(expected_width, expected_height);
        bool grey = false;
        if (channels_in(file.header().channels(), &grey) == 0 || grey)
            return "missing R, G, B channels";
        if (!file.isComplete()) return "truncated";
        if (read_pixels) {
            Image image = detail::read_exr(path);
            for (float v : image.pixels)
                if (!std::isfinite(v)) return "non-finite pixels";
        }
    } catch (const std::exception& ex) {
        return std::string("unreadable (") + ex.what() + ")";
    }
    return {};
}

void write_exr_parts(const fs::path& path, const std::vector<ExrPart>& parts,
                     const ExrAttributes& attributes, ExrPixelType type) {
    ExrPartsLayout layout;
    layout.type = type;
    write_exr_parts(path, parts, attributes, layout);
}

void write_exr_parts(const fs::path& path, const std::vector<ExrPart>& parts,
                     const ExrAttributes& attributes, const ExrPartsLayout& layout) {
    const ExrPixelType type = layout.type;
    if (layout.zip_level != -1 && (layout.zip_level < 1 || layout.zip_level > 9))
        throw Error(path.string() + ": ZIP level " + std::to_string(layout.zip_level) +
                    " is not in 1..9");
    if (parts.empty()) throw Error(path.string() + ": a multi-part EXR needs at least one part");
    for (const ExrPart& part : parts) check_writable(path, part.image);
    write_atomically(path, [&](const fs::path& temp) {
        try {
            std::vector<Imf::Header> headers;
            for (const ExrPart& part : parts) {
                Imf::Header header = header_for(part.image, type);
                header.setName(part.name);
                if (layout.single_tile) {
                    header.setType(Imf::TILEDIMAGE);
                    header.setTileDescription(
                        Imf::TileDescription(part.image.width, part.image.height, Imf::ONE_LEVEL));
                } else {
                    header.setType(Imf::SCANLINEIMAGE);
                }
                // OpenEXR requires every part's displayWindow to agree; parts
                // of other sizes (a pack's probe parts) differ only in their
                // dataWindow, which is what readers size images by.
                if (!headers.empty()) header.displayWindow() = headers.front().displayWindow();
                if (layout.zip_level != -1) header.zipCompressionLevel() = layout.zip_level;
                const bool with_attributes =
                    headers.empty() || !layout.attributes_on_first_part_only;
                if (with_attributes) insert_attributes(header, attributes);
                headers.push_back(std::move(header));
            }
            Imf::MultiPartOutputFile file(temp.c_str(), headers.data(), int(headers.size()));
            for (std::size_t i = 0; i < parts.size(); ++i) {
                std::vector<Imath::half> halves;
                const Imf::FrameBuffer fb = output_frame_buffer(parts[i].image, type, halves);
                if (layout.single_tile) {
                    Imf::TiledOutputPart out(file, int(i));
                    out.setFrameBuffer(fb);
                    out.writeTile(0, 0);
                } else {
                    Imf::OutputPart out(file, int(i));
                    out.setFrameBuffer(fb);
                    out.writePixels(parts[i].image.height);
                }
            }
        } catch (const Error&) {
            throw;
        } catch (const std::exception& ex) {
            throw Error(path.string() + ": cannot write EXR (" + ex.what() + ")");
        }
    });
}

ExrPartsFile read_exr_parts(const fs::path& path, std::size_t max_pixels_per_part) {
    if (!fs::exists(path)) throw Error(path.string() + ": no such file");
    try {
        Imf::MultiPartInputFile file(path.c_str());
        ExrPartsFile result;
        for (int p = 0; p < file.parts(); ++p) {
            const Imf::Header& header = file.header(p);
            const Extent e = extent_of(header);
            if (e.width <= 0 || e.height <= 0 ||
                std::size_t(e.width) * std::size_t(e.height) > max_pixels_per_part)
                throw Error(path.string() + ": part " + std::to_string(p) + " claims " +
                            size_text(e) + " pixels, refusing to allocate");
            bool grey = false;
            const int channels = channels_in(header.channels(), &grey);
            if (channels == 0)
                throw Error(path.string() + ": part " + std::to_string(p) + " has no RGB channels");
            ExrPart part{header.hasName() ? header.name() : std::to_string(p),
                         Image(e.width, e.height, channels)};
            Imf::InputPart in(file, p);
            in.setFrameBuffer(frame_buffer_for(part.image, e, grey));
            in.readPixels(e.y0, e.y0 + e.height - 1);
            if (grey) expand_grey(part.image);
            result.parts.push_back(std::move(part));
        }
        result.attributes = attributes_of(file.header(0));
        return result;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& ex) {
        throw Error(path.string() + ": unreadable EXR (" + ex.what() + ")");
    }
}

}  // namespace sunlapse
