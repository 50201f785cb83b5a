// bake_scripts/gltf_to_pov.py without POV-Ray: what the converter writes for
// the demo hall (camera field of view, handedness, Lambert finishes, every
// primitive) and the one-line errors for bad input. Rendering with it:
// RendererAgreementBakeTest.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "bake_fixture.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using namespace sunlapse::test;

RunResult convert(const fs::path& glb, const std::string& camera, const fs::path& out,
                  int width = 200, int height = 150) {
    return run_command("python3 " + quoted(source_root() / "bake_scripts" / "gltf_to_pov.py") +
                       " " + quoted(glb) + " --camera " + camera + " --width " +
                       std::to_string(width) + " --height " + std::to_string(height) + " -o " +
                       quoted(out));
}

std::size_t count_of(const std::string& text, const std::string& part) {
    std::size_t n = 0;
    for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1))
        ++n;
    return n;
}

class GltfToPov : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!have_program("python3"))
            GTEST_SKIP() << "python3 is not on PATH (Debian package python3)";
        dir_ = scratch_dir();
    }
    fs::path dir_;
};

TEST_F(GltfToPov, DemoHallCameraAndMeshes) {
    const fs::path out = dir_ / "hall.inc";
    const RunResult r = convert(source_root() / "scenes" / "hall.glb", "ViewCamera", out);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string text = read_text(out);
    ASSERT_EQ(count_of(text, "#declare SL_Camera = camera {"), 1u);

    // POV-Ray's angle is horizontal: 2 atan(aspect tan(yfov / 2)) with the
    // hall camera's 60 degree vertical fov and the 4:3 image.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(angle ([0-9.]+))")));
    const double expected_deg = 2.0 * std::atan(4.0 / 3.0 * std::tan(M_PI / 6.0)) * 180.0 / M_PI;
    EXPECT_NEAR(std::stod(m[1]), expected_deg, 1e-4);
    // `right` is aspect long, so that angle keeps the vertical fov.
    ASSERT_TRUE(
        std::regex_search(text, m, std::regex(R"(right <([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)>)")));
    const double right_length = std::hypot(std::stod(m[1]), std::stod(m[2]), std::stod(m[3]));
    EXPECT_NEAR(right_length, 4.0 / 3.0, 1e-6);

    // The hall's camera stands at one end and looks into the hall, towards
    // the other end: its view direction points back across z = 0.
    ASSERT_TRUE(std::regex_search(
        text, m, std::regex(R"(direction <([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)>)")));
    const double direction_z = std::stod(m[3]);
    ASSERT_TRUE(std::regex_search(
        text, m, std::regex(R"(location <([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)>)")));
    const double location_z = std::stod(m[3]);
    EXPECT_LT(direction_z * location_z, 0.0);

    // One mesh2 per primitive, each with normals and a Lambert finish.
    const std::size_t meshes = count_of(text, "mesh2 {");
    EXPECT_GE(meshes, 16u);  // the hall and 15 furniture nodes
    EXPECT_EQ(count_of(text, "normal_vectors {"), meshes);
    EXPECT_EQ(
        count_of(text, "finish { diffuse 1 ambient 0 emission 0 specular 0 phong 0 reflection 0 }"),
        meshes);
}

TEST_F(GltfToPov, MirrorsZ) {
    const fs::path out = dir_ / "hall.inc";
    ASSERT_EQ(convert(source_root() / "scenes" / "hall.glb", "ViewCamera", out, 64, 48).exit_code,
              0);
    const std::string text = read_text(out);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        text, m, std::regex(R"(location <([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)>)")));
    // glTF's camera node sits at the north end, negative z (-Z is north);
    // in POV-Ray's left-handed axes the same point has positive z.
    EXPECT_GT(std::stod(m[3]), 0.0);
    // It looks south (glTF +z), which is POV-Ray's -z.
    ASSERT_TRUE(std::regex_search(
        text, m, std::regex(R"(direction <([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)>)")));
    EXPECT_LT(std::stod(m[3]), 0.0);
}

TEST_F(GltfToPov, BadInputIsOneLineNamingTheFile) {
    const fs::path text_file = dir_ / "not-a-scene.glb";
    std::ofstream(text_file) << "this is not a binary glTF file at all";
    RunResult r = convert(text_file, "ViewCamera", dir_ / "a.inc");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "gltf_to_pov: error: " + text_file.string() +
                            ": not a binary glTF 2.0 file (.glb)\n");
    EXPECT_FALSE(fs::exists(dir_ / "a.inc"));

    r = convert(source_root() / "scenes" / "hall.glb", "NoSuchCamera", dir_ / "b.inc");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "gltf_to_pov: error: " + (source_root() / "scenes" / "hall.glb").string() +
                            ": no perspective camera node named 'NoSuchCamera'\n");

    r = convert(dir_ / "missing.glb", "ViewCamera", dir_ / "c.inc");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_CONTAINS(r.output, "gltf_to_pov: error: ");
    EXPECT_CONTAINS(r.output, "missing.glb");

    const fs::path short_file = dir_ / "short.glb";
    std::ofstream(short_file) << "glTF";
    r = convert(short_file, "ViewCamera", dir_ / "d.inc");
    EXPECT_EQ(r.output,
              "gltf_to_pov: error: " + short_file.string() + ": too short to be a .glb\n");
}

TEST_F(GltfToPov, AnOutputItCannotWriteIsOneLineAndLeavesNoTemporary) {
    const fs::path hall = source_root() / "scenes" / "hall.glb";
    const fs::path missing_folder = dir_ / "no-such-folder" / "a.inc";
    RunResult r = convert(hall, "ViewCamera", missing_folder);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "gltf_to_pov: error: " + missing_folder.string() +
                            ": cannot write: No such file or directory\n");

    // A folder in the output's place: the temporary is written, the rename
    // fails, and the temporary must not stay beside the folder.
    const fs::path folder = dir_ / "taken.inc";
    fs::create_directory(folder);
    r = convert(hall, "ViewCamera", folder);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output,
              "gltf_to_pov: error: " + folder.string() + ": cannot write: Is a directory\n");
    std::vector<std::string> left;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_))
        left.push_back(entry.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{"taken.inc"});
}

}  // namespace
}  // namespace sunlapse
