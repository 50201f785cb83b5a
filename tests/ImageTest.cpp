// The image door: EXR and PNG round trips, multi-part EXR with attributes,
// and the errors bad files give.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/image.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;

Image ramp(int w, int h, int channels) {
    Image image(w, h, channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c)
                // Spans several binades, so half rounding is exercised at many exponents.
                image.at(x, y, c) = std::pow(2.0f, float(x - 8)) * (1.0f + 0.1f * float(y + c)) / 3.0f;
    return image;
}

TEST(ImageTest, FloatExrRoundTripIsExact) {
    const fs::path path = test::scratch_dir() / "float.exr";
    const Image image = ramp(17, 5, 3);
    write_exr(path, image, ExrPixelType::Float);
    const Image back = read_image(path);
    ASSERT_EQ(back.width, 17);
    ASSERT_EQ(back.height, 5);
    ASSERT_EQ(back.channels, 3);
    EXPECT_EQ(back.pixels, image.pixels);
}

TEST(ImageTest, HalfExrRoundTripEqualsHalfRounding) {
    const fs::path path = test::scratch_dir() / "half.exr";
    const Image image = ramp(19, 4, 4);
    write_exr(path, image, ExrPixelType::Half);
    const Image back = read_image(path);
    ASSERT_EQ(back.channels, 4);
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
        // The model of the loss is exactly one rounding to half, nothing more.
        ASSERT_EQ(back.pixels[i], half_rounded(image.pixels[i])) << "sample " << i;
}

TEST(ImageTest, PngRoundTripQuantizesTo8Bits) {
    const fs::path path = test::scratch_dir() / "image.png";
    Image image(7, 3, 3);
    for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = float(i % 11) / 10.0f;
    write_png(path, image);
    const Image back = read_image(path);
    ASSERT_EQ(back.channels, 3);
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
        ASSERT_FLOAT_EQ(back.pixels[i], std::round(image.pixels[i] * 255.0f) / 255.0f);
}

// A 16-bit PNG of 128 x 257 (no gAMA chunk) reads as 128 / 255, as the 8-bit
// file of 128 does. Before, libpng took 16-bit samples for linear light and
// gamma-encoded them (0.729), so `diff` failed two copies of one picture on
// every pixel. Written by Python's zlib, as a tool writes one.
TEST(ImageTest, SixteenBitPngHoldsTheSameDisplayValues) {
    if (!test::have_program("python3")) GTEST_SKIP() << "python3 is not on PATH";
    const fs::path dir = test::scratch_dir();
    const fs::path path = dir / "grey16.png";
    std::ofstream(dir / "write.py") << R"PY(
import struct, sys, zlib
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
row = b"\0" + struct.pack(">HHH", 32896, 32896, 32896) * 4
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 4, 2, 16, 2, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(row * 2)) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
)PY";
    const test::RunResult r =
        test::run_command("python3 '" + (dir / "write.py").string() + "' '" + path.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image image = read_image(path);
    ASSERT_EQ(image.width, 4);
    ASSERT_EQ(image.channels, 3);
    for (const float v : image.pixels) ASSERT_FLOAT_EQ(v, 128.0f / 255.0f);
}

TEST(ImageTest, MultiPartExrKeepsPartsAndAttributes) {
    const fs::path path = test::scratch_dir() / "parts.exr";
    std::vector<ExrPart> parts = {{"basis0", ramp(8, 6, 3)}, {"sky", ramp(8, 6, 3)}};
    ExrAttributes attributes = {{"sunlapse_version", 3},
                                {"sunlapse_mode", std::string("screen")},
                                {"sunlapse_minutes", std::vector<float>{300, 305.5f}}};
    write_exr_parts(path, parts, attributes, ExrPixelType::Half);
    const ExrPartsFile back = read_exr_parts(path);
    ASSERT_EQ(back.parts.size(), 2u);
    EXPECT_EQ(back.parts[0].name, "basis0");
    EXPECT_EQ(back.parts[1].name, "sky");
    EXPECT_EQ(std::get<int>(back.attributes.at("sunlapse_version")), 3);
    EXPECT_EQ(std::get<std::string>(back.attributes.at("sunlapse_mode")), "screen");
    EXPECT_EQ(std::get<std::vector<float>>(back.attributes.at("sunlapse_minutes")),
              (std::vector<float>{300, 305.5f}));
    EXPECT_EQ(back.parts[1].image.pixels[5], half_rounded(parts[1].image.pixels[5]));
}

TEST(ImageTest, MultiPartReaderRefusesHugeParts) {
    const fs::path path = test::scratch_dir() / "big.exr";
    write_exr_parts(path, {{"a", ramp(64, 64, 3)}}, {});
    try {
        read_exr_parts(path, 1000);
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("refusing to allocate"), std::string::npos) << e.what();
    }
}

TEST(ImageTest, ErrorsNameTheFile) {
    const fs::path dir = test::scratch_dir();
    const fs::path garbage = dir / "garbage.exr";
    std::ofstream(garbage) << "this is not an EXR file";
    for (const fs::path& path : {garbage, dir / "missing.png", dir / "picture.tiff"}) {
        if (path.extension() == ".tiff") std::ofstream(path) << "x";
        try {
            read_image(path);
            FAIL() << "expected an Error for " << path;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos)
                << e.what();
        }
    }
}

TEST(ImageTest, CheckExrReportsSizeTruncationAndNonFinite) {
    const fs::path dir = test::scratch_dir();
    const fs::path good = dir / "good.exr";
    write_exr(good, ramp(16, 8, 3));
    EXPECT_EQ(check_exr(good, 16, 8), "");
    EXPECT_NE(check_exr(good, 15, 8).find("expected 15x8"), std::string::npos);
    EXPECT_EQ(check_exr(dir / "none.exr", 16, 8), "missing");

    // A file cut in half, as a killed writer without the rename would leave it.
    const fs::path cut = dir / "cut.exr";
    {
        std::ifstream in(good, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    EXPECT_NE(check_exr(cut, 16, 8), "");

    Image nan_image = ramp(16, 8, 3);
    nan_image.at(3, 2, 1) = std::nanf("");
    const fs::path bad = dir / "nan.exr";
    write_exr(bad, nan_image);
    EXPECT_EQ(check_exr(bad, 16, 8), "non-finite pixels");
}

// Every proper prefix of a file, as a killed writer or a full disk leaves
// it: cut inside the header, inside the offset table, or inside any chunk.
// OpenEXR rebuilds a damaged offset table by scanning the chunks, so a cut
// that keeps every chunk but loses the table's tail must not read as an
// image with lines missing (zeros).
std::vector<std::string> every_prefix(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::vector<std::string> prefixes;
    for (std::size_t n = 0; n < bytes.size(); ++n) prefixes.push_back(bytes.substr(0, n));
    return prefixes;
}

TEST(ImageTest, EveryTruncatedExrIsRefused) {
    const fs::path dir = test::scratch_dir();
    const fs::path good = dir / "good.exr", parts = dir / "parts.exr";
    // 40 lines are three of ZIP's 16-line chunks, so the cuts fall in the
    // header, the offset table and each chunk. The parts file is laid out as
    // a pack is (pack.cpp): one tile per part, attributes on the first.
    write_exr(good, ramp(16, 40, 3));
    ExrPartsLayout as_a_pack;
    as_a_pack.single_tile = true;
    as_a_pack.attributes_on_first_part_only = true;
    write_exr_parts(parts, {{"a", ramp(16, 40, 3)}, {"b", ramp(8, 20, 3)}},
                    {{"k", std::string("v")}}, as_a_pack);
    const fs::path cut = dir / "cut.exr";
    int refused_image = 0, refused_parts = 0, refused_check = 0;
    const std::vector<std::string> image_prefixes = every_prefix(good);
    for (const std::string& prefix : image_prefixes) {
        std::ofstream(cut, std::ios::binary) << prefix;
        try {
            read_image(cut);
            ADD_FAILURE() << "read_image read " << prefix.size() << " of " << image_prefixes.size()
                          << " bytes as an image";
        } catch (const Error&) {
            ++refused_image;
        }
        if (check_exr(cut, 16, 40) != "")
            ++refused_check;
        else
            ADD_FAILURE() << "check_exr passed " << prefix.size() << " bytes";
    }
    const std::vector<std::string> parts_prefixes = every_prefix(parts);
    for (const std::string& prefix : parts_prefixes) {
        std::ofstream(cut, std::ios::binary) << prefix;
        try {
            read_exr_parts(cut);
            ADD_FAILURE() << "read_exr_parts read " << prefix.size() << " of "
                          << parts_prefixes.size() << " bytes";
        } catch (const Error&) {
            ++refused_parts;
        }
    }
    EXPECT_EQ(refused_image, int(image_prefixes.size()));
    EXPECT_EQ(refused_check, int(image_prefixes.size()));
    EXPECT_EQ(refused_parts, int(parts_prefixes.size()));
}

TEST(ImageTest, AtomicWriteLeavesTargetOnFailure) {
    const fs::path target = test::scratch_dir() / "keep.txt";
    write_text_file(target, "old");
    EXPECT_THROW(write_atomically(target,
                                  [](const fs::path& temp) {
                                      std::ofstream(temp) << "partial";
                                      throw Error("interrupted");
                                  }),
                 Error);
    EXPECT_EQ(read_text_file(target), "old");
    int files = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(target.parent_path())) ++files;
    EXPECT_EQ(files, 1) << "the temporary must be removed";
}

// Every verb's output goes through it before any work; the CLI tests show
// each verb's message, this shows each refusal of the check itself.
TEST(ImageTest, CheckOutputPathRefusesWhatCannotOrMustNotBeWritten) {
    const fs::path dir = test::scratch_dir();
    const fs::path input = dir / "in.exr";
    write_text_file(input, "an input");
    const auto refusal = [&](const fs::path& out, const std::string& extension) {
        try {
            check_output_path(out, "-o", extension, {{input, "the input"}});
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_EQ(refusal("", ".exr"), "-o: the output path is empty");
    EXPECT_EQ(refusal(dir, ""), "-o " + dir.string() + ": is a folder, not a file");
    EXPECT_EQ(refusal(dir / "out.png", ".exr"),
              "-o " + (dir / "out.png").string() + ": must be a .exr file");
    EXPECT_EQ(
        refusal(dir / "." / "in.exr", ".exr"),
        "-o " + (dir / "." / "in.exr").string() + ": is the input; write the output elsewhere");
    EXPECT_EQ(refusal(input / "out.exr", ".exr"),
              "-o " + (input / "out.exr").string() + ": " + input.string() + " is not a folder");
    // Folders that do not exist yet are made by the writer: the nearest one
    // that exists decides.
    EXPECT_EQ(refusal(dir / "new" / "deeper" / "OUT.EXR", ".exr"), "accepted");
    // Root may write almost anywhere; a process's /proc folder takes no new
    // file even from root, which is how this check is seen to refuse.
    // (The reason is the kernel's: EPERM or EACCES, by the kernel's version.)
    const fs::path closed = "/proc/1";
    if (!fs::is_directory(closed) || ::access(closed.c_str(), W_OK | X_OK) == 0)
        GTEST_SKIP() << closed << " is writable here, so no folder refuses a new file";
    const std::string reason = std::strerror(errno);
    EXPECT_EQ(refusal(closed / "out.exr", ".exr"),
              "-o /proc/1/out.exr: cannot write into /proc/1: " + reason);
}

// The GL upload packs two halves per 32-bit slot with these bits.
TEST(ImageTest, HalfBitsAreIeeeHalfOfTheRoundedValue) {
    EXPECT_EQ(half_bits(1.0f), 0x3c00u);
    EXPECT_EQ(half_bits(-2.0f), 0xc000u);
    EXPECT_EQ(half_bits(65504.0f), 0x7bffu);               // the largest half
    EXPECT_EQ(half_bits(std::ldexp(1.0f, -24)), 0x0001u);  // the smallest subnormal
    EXPECT_EQ(half_bits(1e6f), 0x7c00u);                   // beyond half: infinity
    EXPECT_EQ(half_bits(0.0f), 0x0000u);
    // Rounds as half_rounded() does: 1 + 2^-11 is a tie, to even (1).
    EXPECT_EQ(half_bits(1.0f + std::ldexp(1.0f, -11)), 0x3c00u);
    EXPECT_EQ(half_rounded(1.0f + std::ldexp(1.0f, -11)), 1.0f);
    EXPECT_EQ(half_bits(0.1f), half_bits(half_rounded(0.1f)));
}

// read_image(), check_output_path(), diff and render all pick by it.
TEST(ImageTest, LowerExtensionIgnoresCaseAndKeepsTheDot) {
    EXPECT_EQ(lower_extension("a/b/Frame.EXR"), ".exr");
    EXPECT_EQ(lower_extension("shot.Png"), ".png");
    EXPECT_EQ(lower_extension("pack.tar.GZ"), ".gz");
    EXPECT_EQ(lower_extension("no_extension"), "");
    EXPECT_EQ(lower_extension(".hidden"), "");
}

}  // namespace
}  // namespace sunlapse
