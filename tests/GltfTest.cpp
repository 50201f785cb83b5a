// The glTF door: a hand-written .gltf with a node hierarchy, several index
// and texture-coordinate component types, a mirrored node, a textured
// material and a camera; every expected world value is worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "sunlapse/error.h"
#include "sunlapse/files.h"
#include "sunlapse/gltf.h"
#include "sunlapse/image.h"
#include "test_support.h"

namespace sunlapse {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Builds buffer views and accessors over one .bin file.
class GltfWriter {
  public:
    json doc = {{"asset", {{"version", "2.0"}}}};

    template <typename T>
    int accessor(const std::vector<T>& values, int component_type, const std::string& type,
                 int count, bool normalized = false, const json& min = nullptr,
                 const json& max = nullptr) {
        while (bytes_.size() % 4)
            bytes_.push_back(0);  // glTF aligns accessors to their component size
        const std::size_t offset = bytes_.size();
        bytes_.resize(offset + values.size() * sizeof(T));
        std::memcpy(bytes_.data() + offset, values.data(), values.size() * sizeof(T));
        doc["bufferViews"].push_back(
            {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
        json a = {{"bufferView", doc["bufferViews"].size() - 1},
                  {"componentType", component_type},
                  {"type", type},
                  {"count", count}};
        if (normalized) a["normalized"] = true;
        if (!min.is_null()) a["min"] = min;
        if (!max.is_null()) a["max"] = max;
        doc["accessors"].push_back(a);
        return int(doc["accessors"].size()) - 1;
    }

    void write(const fs::path& gltf) {
        const fs::path bin = gltf.parent_path() / (gltf.stem().string() + ".bin");
        std::ofstream(bin, std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes_.data()), bytes_.size());
        doc["buffers"] =
            json::array({{{"uri", bin.filename().string()}, {"byteLength", bytes_.size()}}});
        std::ofstream(gltf) << doc.dump(1);
    }

  private:
    std::vector<unsigned char> bytes_;
};

constexpr int kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125, kFloat = 5126;

// One triangle in the local XY plane at x in {1, 0, 0}... see the points below.
fs::path write_hierarchy_scene(const fs::path& dir) {
    GltfWriter w;
    // Local triangle: (1,0,0), (0,1,0), (0,0,1). Normals: +X, (1,1,0)/sqrt2, +Z.
    const std::vector<float> positions = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const float s = 1.0f / std::sqrt(2.0f);
    const std::vector<float> normals = {1, 0, 0, s, s, 0, 0, 0, 1};
    const int pos = w.accessor(positions, kFloat, "VEC3", 3, false, json{0, 0, 0}, json{1, 1, 1});
    const int nor = w.accessor(normals, kFloat, "VEC3", 3);
    const int uv0 = w.accessor(std::vector<float>{0, 0, 1, 0, 0.5f, 1}, kFloat, "VEC2", 3);
    // Lightmap UVs quantised to normalised unsigned shorts (KHR_mesh_quantization style).
    const int uv1 = w.accessor(std::vector<uint16_t>{0, 65535, 65535, 0, 32768, 32768},
                               kUnsignedShort, "VEC2", 3, /*normalized=*/true);
    const int i8 = w.accessor(std::vector<uint8_t>{0, 1, 2, 0}, kUnsignedByte, "SCALAR", 3);
    const int i16 = w.accessor(std::vector<uint16_t>{2, 1, 0, 0}, kUnsignedShort, "SCALAR", 3);
    const int i32 = w.accessor(std::vector<uint32_t>{0, 1, 2}, kUnsignedInt, "SCALAR", 3);

    auto prim = [&](int indices, int material) {
        json p = {{"attributes",
                   {{"POSITION", pos}, {"NORMAL", nor}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}}},
                  {"indices", indices}};
        if (material >= 0) p["material"] = material;
        return p;
    };
    w.doc["meshes"] =
        json::array({{{"name", "tri"}, {"primitives", json::array({prim(i8, 0), prim(i16, 1)})}},
                     {{"name", "tri32"}, {"primitives", json::array({prim(i32, -1)})}}});
    w.doc["materials"] = json::array(
        {{{"name", "red"},
          {"pbrMetallicRoughness",
           {{"baseColorFactor", {0.8, 0.1, 0.1, 1.0}},
            {"roughnessFactor", 0.5},
            {"metallicFactor", 0.0}}}},
         {{"name", "textured"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    w.doc["textures"] = json::array({{{"source", 0}}});
    w.doc["images"] = json::array({{{"uri", "tex.png"}}});
    const float h = std::sqrt(0.5f);
    w.doc["nodes"] = json::array({
        // 0: parent, 90 degrees about +Z, then moved to x = 10.
        {{"name", "Parent"},
         {"translation", {10, 0, 0}},
         {"rotation", {0, 0, h, h}},
         {"children", {1, 2, 3}}},
        // 1: child given as a matrix: scale x by 2, move up by 1 (column-major).
        {{"name", "Stretched"},
         {"mesh", 0},
         {"matrix", {2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1}}},
        // 2: the camera, 5 m along the parent's local +X.
        {{"name", "ViewCamera"}, {"camera", 0}, {"translation", {5, 0, 0}}},
        // 3: a mirrored copy (scale x by -1).
        {{"name", "Mirror"}, {"mesh", 1}, {"scale", {-1, 1, 1}}},
    });
    w.doc["cameras"] =
        json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.6}, {"znear", 0.1}}}}});
    w.doc["scenes"] = json::array({{{"nodes", {0}}}});
    w.doc["scene"] = 0;

    Image texture(2, 1, 3);
    texture.at(0, 0, 0) = 1.0f;             // red
    texture.at(1, 0, 1) = 128.0f / 255.0f;  // half green
    texture.at(1, 0, 2) = 1.0f;             // blue
    write_png(dir / "tex.png", texture);
    const fs::path gltf = dir / "hierarchy.gltf";
    w.write(gltf);
    return gltf;
}

void expect_vec3(const glm::vec3& got, const glm::vec3& want, float tolerance,
                 const std::string& what) {
    EXPECT_NEAR(got.x, want.x, tolerance) << what;
    EXPECT_NEAR(got.y, want.y, tolerance) << what;
    EXPECT_NEAR(got.z, want.z, tolerance) << what;
}

// Float matrices and quaternions: a few ulps of 10 m.
constexpr float kTolerance = 1e-5f;

TEST(Gltf, FlattensTheHierarchyToWorldPositionsAndNormals) {
    const fs::path dir = test::scratch_dir();
    const GltfScene scene = load_gltf(write_hierarchy_scene(dir));
    ASSERT_EQ(scene.meshes.size(), 3u);  // two primitives of "Stretched", one of "Mirror"
    const GltfMesh& m = scene.meshes[0];
    EXPECT_EQ(m.name, "Stretched");
    ASSERT_EQ(m.positions.size(), 3u);
    // By hand: child scales x by 2 and lifts y by 1; the parent turns
    // (x, y) into (-y, x) and adds 10 to x.
    // (1,0,0) -> (2,1,0) -> (-1,2,0) -> (9,2,0)
    expect_vec3(m.positions[0], {9, 2, 0}, kTolerance, "p0");
    // (0,1,0) -> (0,2,0) -> (-2,0,0) -> (8,0,0)
    expect_vec3(m.positions[1], {8, 0, 0}, kTolerance, "p1");
    // (0,0,1) -> (0,1,1) -> (-1,0,1) -> (9,0,1)
    expect_vec3(m.positions[2], {9, 0, 1}, kTolerance, "p2");
    // Normals by the inverse transpose: diag(1/2, 1, 1), then the turn.
    // +X -> +X -> +Y
    expect_vec3(m.normals[0], {0, 1, 0}, kTolerance, "n0");
    // (1,1,0)/sqrt2 -> (0.5,1,0) normalised = (1,2,0)/sqrt5 -> (-2,1,0)/sqrt5.
    // (Transforming by the matrix itself would give (-1,2,0)/sqrt5.)
    const float r5 = 1.0f / std::sqrt(5.0f);
    expect_vec3(m.normals[1], {-2 * r5, r5, 0}, kTolerance, "n1");
    expect_vec3(m.normals[2], {0, 0, 1}, kTolerance, "n2");
    for (const glm::vec3& n : m.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f);
}

TEST(Gltf, ReadsEveryIndexTypeAndBothTexcoordSets) {
    const GltfScene scene = load_gltf(write_hierarchy_scene(test::scratch_dir()));
    ASSERT_EQ(scene.meshes.size(), 3u);
    EXPECT_EQ(scene.meshes[0].indices, (std::vector<unsigned>{0, 1, 2}));  // unsigned byte
    EXPECT_EQ(scene.meshes[1].indices, (std::vector<unsigned>{2, 1, 0}));  // unsigned short
    // unsigned int, on the mirrored node: winding swapped to stay counter-clockwise.
    EXPECT_EQ(scene.meshes[2].indices, (std::vector<unsigned>{0, 2, 1}));
    const GltfMesh& m = scene.meshes[0];
    ASSERT_EQ(m.uv0.size(), 3u);
    EXPECT_FLOAT_EQ(m.uv0[2].x, 0.5f);
    EXPECT_FLOAT_EQ(m.uv0[2].y, 1.0f);
    ASSERT_EQ(m.uv1.size(), 3u);
    EXPECT_FLOAT_EQ(m.uv1[0].y, 1.0f);                 // 65535 / 65535
    EXPECT_FLOAT_EQ(m.uv1[2].x, 32768.0f / 65535.0f);  // normalised, not raw
}

TEST(Gltf, MirroredNodeKeepsOutwardNormals) {
    const GltfScene scene = load_gltf(write_hierarchy_scene(test::scratch_dir()));
    const GltfMesh& mirror = scene.meshes[2];
    EXPECT_EQ(mirror.name, "Mirror");
    // Local (1,0,0) -> (-1,0,0) -> turned (0,-1,0) -> (10,-1,0); its normal
    // +X -> -X -> (0,-1,0).
    expect_vec3(mirror.positions[0], {10, -1, 0}, kTolerance, "mirror p0");
    expect_vec3(mirror.normals[0], {0, -1, 0}, kTolerance, "mirror n0");
    // The geometric normal of the (re-wound) triangle agrees with the vertex normals.
    const auto& p = mirror.positions;
    const auto& i = mirror.indices;
    const glm::vec3 face = glm::cross(p[i[1]] - p[i[0]], p[i[2]] - p[i[0]]);
    const glm::vec3 mean = mirror.normals[0] + mirror.normals[1] + mirror.normals[2];
    EXPECT_GT(glm::dot(face, mean), 0.0f);
}

// glTF's texCoord picks the UV set a texture is sampled with; the renderer
// samples the albedo with that set, and a set the meshes do not keep is
// refused rather than painted with the wrong UVs.
TEST(Gltf, TheBaseColourTexturesUvSetIsKeptAndAnUnreadOneRefused) {
    const fs::path dir = test::scratch_dir();
    const fs::path gltf = write_hierarchy_scene(dir);
    EXPECT_EQ(load_gltf(gltf).materials[1].base_color_texcoord, 0);  // glTF's default
    const json original = json::parse(read_text_file(gltf));
    for (const int set : {1, 2}) {
        json doc = original;
        doc["materials"][1]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = set;
        const fs::path edited = dir / ("texcoord" + std::to_string(set) + ".gltf");
        std::ofstream(edited) << doc.dump();
        if (set == 1) {
            EXPECT_EQ(load_gltf(edited).materials[1].base_color_texcoord, 1);
            continue;
        }
        const std::string message = test::error_of([&] { load_gltf(edited); });
        EXPECT_NE(message.find(edited.string() +
                               ": material 'textured': its base colour texture is sampled with "
                               "TEXCOORD_2, and only TEXCOORD_0 and TEXCOORD_1 are read"),
                  std::string::npos)
            << message;
    }
}

TEST(Gltf, MaterialsAndDecodedTextures) {
    const GltfScene scene = load_gltf(write_hierarchy_scene(test::scratch_dir()));
    ASSERT_EQ(scene.materials.size(), 2u);
    EXPECT_EQ(scene.materials[0].name, "red");
    EXPECT_FLOAT_EQ(scene.materials[0].base_color.r, 0.8f);
    EXPECT_FLOAT_EQ(scene.materials[0].base_color.g, 0.1f);
    EXPECT_FLOAT_EQ(scene.materials[0].roughness, 0.5f);
    EXPECT_EQ(scene.materials[0].base_color_texture, -1);
    EXPECT_EQ(scene.materials[1].base_color_texture, 0);
    EXPECT_FLOAT_EQ(scene.materials[1].base_color.r, 1.0f);  // glTF's default factor
    EXPECT_EQ(scene.meshes[0].material, 0);
    EXPECT_EQ(scene.meshes[1].material, 1);
    EXPECT_EQ(scene.meshes[2].material, -1);
    ASSERT_EQ(scene.textures.size(), 1u);
    const Image& t = scene.textures[0];
    ASSERT_EQ(t.width, 2);
    ASSERT_EQ(t.height, 1);
    EXPECT_FLOAT_EQ(t.at(0, 0, 0), 1.0f);
    EXPECT_FLOAT_EQ(t.at(0, 0, 1), 0.0f);
    EXPECT_FLOAT_EQ(t.at(1, 0, 1), 128.0f / 255.0f);
    EXPECT_FLOAT_EQ(t.at(1, 0, 2), 1.0f);
}

TEST(Gltf, CameraHasItsFovAndWorldMatrix) {
    const GltfScene scene = load_gltf(write_hierarchy_scene(test::scratch_dir()));
    ASSERT_EQ(scene.cameras.size(), 1u);
    const GltfCamera* c = scene.find_camera("ViewCamera");
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(scene.find_camera("Nobody"), nullptr);
    EXPECT_FLOAT_EQ(c->yfov_radians, 0.6f);
    // (5,0,0) in the parent -> turned (0,5,0) -> (10,5,0).
    expect_vec3(c->position(), {10, 5, 0}, kTolerance, "camera position");
    // It looks down its local -Z, which the turn about Z leaves at world -Z.
    const glm::vec3 forward = -glm::vec3(c->world[2]);
    expect_vec3(forward, {0, 0, -1}, kTolerance, "camera forward");
}

TEST(Gltf, BoundsWithAndWithoutGeometryAgree) {
    const fs::path gltf = write_hierarchy_scene(test::scratch_dir());
    const GltfScene full = load_gltf(gltf);
    const GltfScene light = load_gltf(gltf, /*geometry=*/false);
    EXPECT_TRUE(light.meshes.empty());
    EXPECT_TRUE(light.textures.empty());
    ASSERT_EQ(light.cameras.size(), 1u);
    // All vertices: (9,2,0) (8,0,0) (9,0,1) and mirrored (10,-1,0) (9,0,0) (10,0,1).
    expect_vec3(full.bounds_min, {8, -1, 0}, kTolerance, "full min");
    expect_vec3(full.bounds_max, {10, 2, 1}, kTolerance, "full max");
    // The cheap load transforms the accessors' min/max boxes (the unit cube)
    // instead; by hand their corners span the same box here.
    expect_vec3(light.bounds_min, {8, -1, 0}, kTolerance, "light min");
    expect_vec3(light.bounds_max, {10, 2, 1}, kTolerance, "light max");
}

TEST(Gltf, MissingNormalsAreComputedFromTheFaces) {
    const fs::path dir = test::scratch_dir();
    GltfWriter w;
    const int pos = w.accessor(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 0, -1}, kFloat, "VEC3", 3);
    w.doc["meshes"] =
        json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}}})}}});
    w.doc["nodes"] = json::array({{{"name", "Floor"}, {"mesh", 0}}});
    w.doc["scenes"] = json::array({{{"nodes", {0}}}});
    w.write(dir / "floor.gltf");
    const GltfScene scene = load_gltf(dir / "floor.gltf");
    ASSERT_EQ(scene.meshes.size(), 1u);
    // Counter-clockwise seen from above: the face normal is +Y.
    for (const glm::vec3& n : scene.meshes[0].normals)
        expect_vec3(n, {0, 1, 0}, kTolerance, "face normal");
    EXPECT_EQ(scene.meshes[0].indices, (std::vector<unsigned>{0, 1, 2}));
    EXPECT_TRUE(scene.meshes[0].uv0.empty());
}

TEST(Gltf, BadFilesAreErrorsNamingTheFile) {
    const fs::path dir = test::scratch_dir();
    try {
        load_gltf(dir / "absent.glb");
        FAIL() << "no error for a missing file";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("absent.glb"), std::string::npos) << e.what();
    }
    std::ofstream(dir / "junk.gltf") << "{ not json";
    try {
        load_gltf(dir / "junk.gltf");
        FAIL() << "no error for junk";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("junk.gltf: not a readable glTF file"),
                  std::string::npos)
            << e.what();
    }
    // Not glTF at all: said so in words, not in a JSON parser's.
    std::ofstream(dir / "empty.glb").close();
    EXPECT_EQ(test::error_of([&] { load_gltf(dir / "empty.glb"); }),
              (dir / "empty.glb").string() + ": empty file, not a glTF file");
    std::ofstream(dir / "garbage.glb") << "\x86\x01binary";
    EXPECT_EQ(test::error_of([&] { load_gltf(dir / "garbage.glb"); }),
              (dir / "garbage.glb").string() +
                  ": not a glTF file (neither binary glTF, which starts with \"glTF\", nor glTF "
                  "JSON)");
    // An index past the vertices is caught at the door, not by a renderer later.
    GltfWriter w;
    const int pos = w.accessor(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, kFloat, "VEC3", 3);
    const int idx = w.accessor(std::vector<uint16_t>{0, 1, 7, 0}, kUnsignedShort, "SCALAR", 3);
    w.doc["meshes"] = json::array(
        {{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}}});
    w.doc["nodes"] = json::array({{{"mesh", 0}}});
    w.write(dir / "badindex.gltf");
    try {
        load_gltf(dir / "badindex.gltf");
        FAIL() << "no error for an index out of range";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("index 7 past the vertex count"), std::string::npos)
            << e.what();
    }
}

// An accessor's count is the file's word, not the buffer's: one far larger
// than its buffer view holds is refused before anything is sized by it. The
// first count is 2^64 / 3 rounded up, whose 3 floats an element and 12-byte
// stride wrap size_t to a 2-float vector and an 8-byte extent (a heap
// overflow before the check came first and was made wrap-proof); the second
// asked for 12 TB.
TEST(Gltf, AnAccessorLargerThanItsBufferIsRefusedNamingTheFile) {
    const fs::path dir = test::scratch_dir();
    for (const unsigned long long count : {6148914691236517206ull, 1000000000000ull}) {
        GltfWriter w;
        const int pos =
            w.accessor(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, kFloat, "VEC3", 3);
        w.doc["accessors"][pos]["count"] = count;
        w.doc["meshes"] =
            json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}}})}}});
        w.doc["nodes"] = json::array({{{"name", "Floor"}, {"mesh", 0}}});
        w.doc["scenes"] = json::array({{{"nodes", {0}}}});
        const fs::path path = dir / ("count" + std::to_string(count) + ".gltf");
        w.write(path);
        EXPECT_EQ(test::error_of([&] { load_gltf(path); }),
                  path.string() +
                      ": mesh 0 primitive 0 POSITION: accessor runs past the end of "
                      "its buffer")
            << count;
    }
}

TEST(Gltf, FileHashFollowsTheBytes) {
    const fs::path dir = test::scratch_dir();
    std::ofstream(dir / "a") << "sunlapse";
    std::ofstream(dir / "b") << "sunlapse";
    std::ofstream(dir / "c") << "sunlapsf";
    EXPECT_EQ(file_hash(dir / "a"), file_hash(dir / "b"));
    EXPECT_NE(file_hash(dir / "a"), file_hash(dir / "c"));
    EXPECT_EQ(file_hash(dir / "a").size(), 16u);
    EXPECT_THROW(file_hash(dir / "absent"), Error);
}

// load_gltf() reads the file once and hashes those bytes: the scene's hash is
// file_hash()'s, and a .gltf named by a relative path still finds its .bin and
// its texture beside it.
TEST(Gltf, SceneCarriesTheHashOfTheBytesItParsed) {
    const fs::path gltf = write_hierarchy_scene(test::scratch_dir());
    const GltfScene scene = load_gltf(gltf);
    EXPECT_EQ(scene.file_hash, file_hash(gltf));

    const fs::path before = fs::current_path();
    fs::current_path(gltf.parent_path().parent_path());
    GltfScene relative;
    try {
        relative = load_gltf(gltf.parent_path().filename() / gltf.filename());
    } catch (...) {
        fs::current_path(before);
        throw;
    }
    fs::current_path(before);
    EXPECT_EQ(relative.file_hash, scene.file_hash);
    ASSERT_EQ(relative.meshes.size(), scene.meshes.size());
    EXPECT_EQ(relative.meshes[0].positions, scene.meshes[0].positions);
    ASSERT_EQ(relative.textures.size(), 1u);
    EXPECT_EQ(relative.textures[0].pixels, scene.textures[0].pixels);
}

}  // namespace
}  // namespace sunlapse
