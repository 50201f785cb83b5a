// The charts of an atlas (importer/include/sunlapse/atlas_import.h,
// atlas_chart_ids): the regions the importer denoises an atlas bake within,
// from the lightmap UVs (TEXCOORD_1) alone (pure: no renderer). The
// expected ids are computed here from the charts' rectangles in texels, not
// by the function's rasteriser.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "mini_gltf.h"
#include "sunlapse/atlas_import.h"
#include "sunlapse/error.h"
#include "sunlapse/import_denoise.h"
#include "test_support.h"

namespace sunlapse {
namespace {

// A chart's texels: the texel centres its uv1 rectangle covers, inclusive.
struct TexelRect {
    int x0, y0, x1, y1;
};

// Manhattan distance (4-neighbour dilation steps) from texel (x, y) to a rectangle.
int steps_to(const TexelRect& r, int x, int y) {
    const int dx = std::max({r.x0 - x, 0, x - r.x1});
    const int dy = std::max({r.y0 - y, 0, y - r.y1});
    return dx + dy;
}

// What the contract says each texel's chart is, for charts that are
// rectangles: inside one, or in its margin ring and strictly nearer to it
// than to any other; else 0. Ids are the charts' positions + 1.
std::uint32_t expected_chart(const std::vector<TexelRect>& charts, int margin, int x, int y) {
    int best = margin + 1, who = -1;
    bool tie = false;
    for (std::size_t c = 0; c < charts.size(); ++c) {
        const int d = steps_to(charts[c], x, y);
        if (d < best) {
            best = d;
            who = int(c);
            tie = false;
        } else if (d == best) {
            tie = true;
        }
    }
    return (who < 0 || tie) ? 0 : std::uint32_t(who + 1);
}

// Adds a quad to `mesh` whose uv1 spans texel centres a little inside
// [x0 - 0.4, x1 + 0.4] x [y0 - 0.4, y1 + 0.4] of a W x H atlas (so exactly
// the texels x0..x1, y0..y1 have their centre on it). split: its two
// triangles share no vertex index, only bit-identical uv1 values (how an
// exporter writes a chart across a normal seam).
void add_quad(GltfMesh& mesh, const TexelRect& r, int width, int height, bool split) {
    const auto uv = [&](double x, double y) {
        return glm::vec2(float((x + 0.5) / width), float((y + 0.5) / height));
    };
    const glm::vec2 corners[4] = {uv(r.x0 - 0.4, r.y0 - 0.4), uv(r.x1 + 0.4, r.y0 - 0.4),
                                  uv(r.x1 + 0.4, r.y1 + 0.4), uv(r.x0 - 0.4, r.y1 + 0.4)};
    const auto vertex = [&](int corner) {
        mesh.positions.push_back({corners[corner].x, 0, corners[corner].y});
        mesh.normals.push_back({0, 1, 0});
        mesh.uv1.push_back(corners[corner]);
        return unsigned(mesh.positions.size() - 1);
    };
    if (split) {
        for (int corner : {0, 1, 2, 0, 2, 3}) mesh.indices.push_back(vertex(corner));
    } else {
        const unsigned first = vertex(0);
        for (int corner = 1; corner < 4; ++corner) vertex(corner);
        for (unsigned i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(first + i);
    }
}

void expect_ids(const AtlasCharts& got, const std::vector<TexelRect>& charts, int margin) {
    ASSERT_EQ(got.ids.size(), std::size_t(got.width) * std::size_t(got.height));
    EXPECT_EQ(got.charts, int(charts.size()));
    int wrong = 0;
    for (int y = 0; y < got.height; ++y)
        for (int x = 0; x < got.width; ++x) {
            const std::uint32_t want = expected_chart(charts, margin, x, y);
            const std::uint32_t have =
                got.ids[std::size_t(y) * std::size_t(got.width) + std::size_t(x)];
            if (have != want && ++wrong <= 5)
                ADD_FAILURE() << "texel (" << x << ", " << y << "): chart " << have << ", expected "
                              << want;
        }
    EXPECT_EQ(wrong, 0);
}

TEST(AtlasCharts, TwoIslandsOfAMiniGltfGetTwoIdsAndEverythingElseZero) {
    // The atlas test scene written and read as a file: the floor's uv1 spans
    // u 0.05..0.45, v 0.1..0.9, the wall's u 0.55..0.95 (mini_gltf.h). At
    // 64 x 48 texel centres (x + 0.5) / 64 in those spans are x 3..28 and
    // 35..60, (y + 0.5) / 48 are y 5..42.
    const auto dir = test::scratch_dir();
    test::write_atlas_gltf(dir / "atlas.gltf", test::atlas_test_quads(), "Camera", {0, 1.5f, 4},
                           {0, 0.5f, 0});
    const AtlasCharts got = atlas_chart_ids(load_gltf(dir / "atlas.gltf"), 64, 48);
    expect_ids(got, {{3, 5, 28, 42}, {35, 5, 60, 42}}, kAtlasBakeMarginTexels);
    // Both ids appear, and texels beyond the margin are outside every chart.
    const std::set<std::uint32_t> ids(got.ids.begin(), got.ids.end());
    EXPECT_EQ(ids, (std::set<std::uint32_t>{0, 1, 2}));
    EXPECT_EQ(got.ids[0], 0u);
}

TEST(AtlasCharts, IslandsAreFoundByTheirUvsNotByMeshesAndRingsThatMeetAreNobodys) {
    // One mesh, three quads: A and B are split at a "seam" (no shared vertex
    // index) yet are one island; C is another island of the same mesh, 7
    // texels from A: with a margin of 4 the middle texel column is 4 steps
    // from both and holds both charts' light, so it is 0.
    const int width = 40, height = 24, margin = 4;
    GltfMesh mesh;
    mesh.name = "Hall";
    add_quad(mesh, {2, 3, 9, 12}, width, height, /*split=*/true);  // A
    const TexelRect c{17, 3, 25, 12};  // 7 texels (10..16) between A's x = 9 and C's x = 17
    add_quad(mesh, c, width, height, /*split=*/false);
    GltfScene scene;
    scene.meshes.push_back(mesh);
    // A second mesh whose quad continues A's island (sharing A's top uv edge) is
    // the same chart.
    GltfMesh below;
    below.name = "Step";
    add_quad(below, {2, 13, 9, 18}, width, height, false);
    // Make the shared edge bit-identical: A's bottom corners are this quad's top ones.
    below.uv1[0] = mesh.uv1[5];  // A's corner 3 (x0, y1)
    below.uv1[1] = mesh.uv1[2];  // A's corner 2 (x1, y1)
    scene.meshes.push_back(below);
    const AtlasCharts got = atlas_chart_ids(scene, width, height, margin);
    // A and the step together cover x 2..9, y 3..18 (their shared edge lies
    // at texel y 12.4, between A's last row of centres and the step's first).
    expect_ids(got, {{2, 3, 9, 18}, c}, margin);
    const std::uint32_t middle = got.ids[std::size_t(8) * width + 13];
    EXPECT_EQ(middle, 0u) << "texel (13, 8) is 4 steps from both charts";
}

TEST(AtlasCharts, TheImportersDenoisingNeverMixesCharts) {
    // An atlas bake of the mini scene (floor and wall charts), one frame of
    // noisy light, denoised by the importer's stage (denoise_bake_frames ->
    // bake_denoise_guide -> atlas_denoise_guide). Changing the wall's light
    // must leave every floor texel bit for bit, and texels outside every
    // chart come back as baked.
    const auto dir = test::scratch_dir();
    test::write_atlas_gltf(dir / "scene_atlas.gltf", test::atlas_test_quads(), "Camera",
                           {0, 1.5f, 4}, {0, 0.5f, 0});
    const int w = 64, h = 48;
    Bake bake;
    bake.dir = dir;
    bake.manifest.mode = "atlas";
    bake.manifest.atlas_scene = "scene_atlas.gltf";
    bake.manifest.width = w;
    bake.manifest.height = h;
    const AtlasCharts charts = atlas_chart_ids(load_gltf(dir / "scene_atlas.gltf"), w, h);
    const std::uint32_t floor = charts.ids[std::size_t(20) * w + 15];
    ASSERT_NE(floor, 0u);
    const auto frame = [&](float wall_light) {
        Image light(w, h, 3), noise(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) {
                    const std::uint32_t id = charts.ids[std::size_t(y) * w + std::size_t(x)];
                    // A deterministic +-0.25 pattern as the two half renders' difference.
                    const float n = 0.25f * float(((x * 7 + y * 13 + c * 5) % 11) - 5) / 5.0f;
                    const float base =
                        id == 0 ? 0.3f : (id == floor ? 1.0f + 0.02f * x : wall_light);
                    light.at(x, y, c) = base + n;
                    noise.at(x, y, c) = n;
                }
        Bake b = bake;
        b.indirect = {light};
        b.noise = {noise};
        return b;
    };
    Bake a = frame(5.0f), b = frame(9.0f);
    const Image as_baked = a.indirect[0];
    denoise_bake_frames(a, {0}, DenoiseOptions{}, {});
    denoise_bake_frames(b, {0}, DenoiseOptions{}, {});
    long floor_texels = 0, floor_changed = 0, mixed = 0, outside_changed = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::uint32_t id = charts.ids[std::size_t(y) * w + std::size_t(x)];
            for (int c = 0; c < 3; ++c) {
                const float da = a.indirect[0].at(x, y, c), db = b.indirect[0].at(x, y, c);
                if (id == floor) {
                    floor_texels += c == 0;
                    mixed += da != db;
                    floor_changed += da != as_baked.at(x, y, c);
                } else if (id == 0) {
                    outside_changed += da != as_baked.at(x, y, c);
                }
            }
        }
    EXPECT_EQ(mixed, 0) << "floor texels that saw the wall's light";
    EXPECT_EQ(outside_changed, 0) << "texels outside every chart are returned as baked";
    // Not vacuous: the floor itself was filtered. floor_changed counts
    // channel values (3 a texel), so more than floor_texels is more than a
    // third of them: a filter that ran, not a few texels at the chart's edge.
    EXPECT_GT(floor_changed, floor_texels);
}

TEST(AtlasCharts, AMeshWithoutLightmapUvsIsNamed) {
    GltfScene scene;
    GltfMesh mesh;
    mesh.name = "Teapot";
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh.indices = {0, 1, 2};
    scene.meshes.push_back(mesh);
    const std::string message = test::error_of([&] { atlas_chart_ids(scene, 8, 8); });
    EXPECT_NE(message.find("mesh \"Teapot\" has no TEXCOORD_1"), std::string::npos) << message;
}

}  // namespace
}  // namespace sunlapse
