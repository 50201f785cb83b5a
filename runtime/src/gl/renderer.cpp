// The GL renderer (see renderer.h and docs/runtime.md).
#include "sunlapse/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "gl/atlas_background.h"
#include "gl/gl_program.h"
#include "gl/pixel_filter.h"
#include "gl/probe_light.h"
#include "sunlapse/error.h"
#include "sunlapse/lookup_modes.h"

namespace sunlapse {
namespace {

// Where jittered pass i of `passes` shifts the geometry, in supersampled
// pixels: Direct3D 11's standard sample positions for 2, 4 and 8 samples
// (in 1/16 of a pixel, about the sample's centre), an N-rooks pattern whose
// rotation resolves near-axis edges at 1 / (S * passes) of a pixel.
glm::vec2 jitter_shift(int passes, int i) {
    static constexpr int k2[2][2] = {{4, 4}, {-4, -4}};
    static constexpr int k4[4][2] = {{-2, -6}, {6, -2}, {-6, 2}, {2, 6}};
    static constexpr int k8[8][2] = {{1, -3}, {-1, 3},  {5, 1}, {-3, -5},
                                     {-5, 5}, {-7, -1}, {3, 7}, {7, -7}};
    const int* p = passes == 2 ? k2[i] : passes == 4 ? k4[i] : passes == 8 ? k8[i] : nullptr;
    return p ? glm::vec2(float(p[0]), float(p[1])) / 16.0f : glm::vec2(0.0f);
}

struct Vertex {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec2 uv;
    glm::vec2 uv1;  // TEXCOORD_1: where an atlas pack's light is
};

struct DrawItem {
    GLsizei index_count = 0;
    std::size_t first_index = 0;
    GLint base_vertex = 0;
    glm::vec4 base_color{1.0f};
    int texture = -1;  // index into Renderer::Impl::albedo
    bool dynamic = false;
};

// Per-vertex normals from the faces, for meshes that come without any.
std::vector<glm::vec3> face_normals(const GltfMesh& mesh) {
    std::vector<glm::vec3> n(mesh.positions.size(), glm::vec3(0.0f));
    for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
        const glm::vec3& a = mesh.positions[mesh.indices[i]];
        const glm::vec3& b = mesh.positions[mesh.indices[i + 1]];
        const glm::vec3& c = mesh.positions[mesh.indices[i + 2]];
        const glm::vec3 f = glm::cross(b - a, c - a);  // area-weighted
        for (int j = 0; j < 3; ++j) n[mesh.indices[i + std::size_t(j)]] += f;
    }
    for (glm::vec3& v : n) v = glm::length(v) > 0 ? glm::normalize(v) : glm::vec3(0, 1, 0);
    return n;
}

}  // namespace

struct Renderer::Impl {
    RendererSettings settings;
    int pack_width = 0, pack_height = 0;
    GltfCamera camera;
    // The view drawn: the named camera's (its own matrix, roll and all) unless
    // set_view() turned or moved it.
    CameraView view;
    glm::mat4 view_world{1.0f};  // camera-to-world
    std::string mode;            // the pack's
    IndirectLight indirect;
    ProbeLight probes;  // added objects' indirect light, when the pack has probes

    std::vector<Vertex> vertices;
    std::vector<unsigned> indices;
    std::vector<DrawItem> draws;
    std::vector<gl::GlName> albedo;
    std::size_t albedo_bytes = 0;
    // The box around all geometry, added objects included, and around the
    // pack's scene alone (empty while it has none).
    glm::vec3 bounds_min{std::numeric_limits<float>::max()};
    glm::vec3 bounds_max{-std::numeric_limits<float>::max()};
    glm::vec3 scene_min{std::numeric_limits<float>::max()};
    glm::vec3 scene_max{-std::numeric_limits<float>::max()};
    std::vector<std::pair<glm::vec3, glm::vec3>> added_bounds;  // per added object

    gl::GlName scene_program, shadow_program, screen_light_program, tonemap_program;
    gl::GlName cubemap_light_program, atlas_light_program;  // the other modes' light passes
    gl::GlName vao, vbo, ibo, empty_vao;
    bool geometry_uploaded = false;  // vertices, indices and draws are on the GPU
    // What the shadow map holds: the sun's projection it was drawn with, and
    // whether it was drawn at all (no direct light: cleared). Reset by
    // add_meshes(); the map depends on nothing else.
    struct ShadowDrawn {
        glm::mat4 light_view_projection;
        bool sun_lit = false;
    };
    std::optional<ShadowDrawn> shadow_drawn;
    gl::GlName frame_ubo, draw_ubo;
    GLint draw_stride = 0;
    gl::GlName shadow_texture, shadow_fbo, shadow_compare_sampler, shadow_raw_sampler,
        albedo_sampler;
    gl::GlName color, depth, fbo;
    // With supersampling S > 1 the direct light is drawn S x larger here and
    // resolved into `color` by the pixel filter (gl/pixel_filter.h).
    gl::GlName ss_color, ss_depth, ss_fbo;
    std::unique_ptr<gl::PixelFilter> pixel_filter;
    std::unique_ptr<gl::AtlasBackground> background;  // atlas packs with a sky_environment
    mutable gl::GlName display_color, display_fbo;
    mutable int display_w = 0, display_h = 0;
    gl::GlName timer;
    bool timer_pending = false;
    int width = 0, height = 0;

    Impl(const Pack& pack, RendererSettings s)
        : settings(s), indirect(pack, s.lookup), probes(pack) {}

    void add_meshes(const GltfScene& scene, const glm::mat4& transform, bool dynamic) {
        const int texture_base = int(albedo.size());
        if (dynamic)
            added_bounds.emplace_back(glm::vec3(std::numeric_limits<float>::max()),
                                      glm::vec3(-std::numeric_limits<float>::max()));
        // The box of what this call adds: the pack's scene, or one object.
        glm::vec3& own_min = dynamic ? added_bounds.back().first : scene_min;
        glm::vec3& own_max = dynamic ? added_bounds.back().second : scene_max;
        for (const Image& t : scene.textures) upload_albedo(t);
        const glm::mat3 normal_transform = glm::transpose(glm::inverse(glm::mat3(transform)));
        for (const GltfMesh& mesh : scene.meshes) {
            if (mesh.indices.empty() || mesh.positions.empty()) continue;
            DrawItem item;
            item.index_count = GLsizei(mesh.indices.size());
            item.first_index = indices.size();
            item.base_vertex = GLint(vertices.size());
            item.dynamic = dynamic;
            // The UV set the albedo texture is sampled with (glTF's texCoord).
            const std::vector<glm::vec2>* albedo_uvs = &mesh.uv0;
            if (mesh.material >= 0 && mesh.material < int(scene.materials.size())) {
                const GltfMaterial& mat = scene.materials[std::size_t(mesh.material)];
                item.base_color = mat.base_color;
                if (mat.base_color_texture >= 0 &&
                    mat.base_color_texture < int(scene.textures.size()))
                    item.texture = texture_base + mat.base_color_texture;
                if (mat.base_color_texcoord == 1) albedo_uvs = &mesh.uv1;
            }
            const std::vector<glm::vec2>& albedo_uv = *albedo_uvs;
            const std::vector<glm::vec3> computed = mesh.normals.size() == mesh.positions.size()
                                                        ? std::vector<glm::vec3>{}
                                                        : face_normals(mesh);
            const std::vector<glm::vec3>& normals = computed.empty() ? mesh.normals : computed;
            for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
                Vertex v;
                v.position = glm::vec3(transform * glm::vec4(mesh.positions[i], 1.0f));
                v.normal = glm::normalize(normal_transform * normals[i]);
                v.uv = i < albedo_uv.size() ? albedo_uv[i] : glm::vec2(0.0f);
                v.uv1 = i < mesh.uv1.size() ? mesh.uv1[i] : glm::vec2(0.0f);
                bounds_min = glm::min(bounds_min, v.position);
                bounds_max = glm::max(bounds_max, v.position);
                own_min = glm::min(own_min, v.position);
                own_max = glm::max(own_max, v.position);
                vertices.push_back(v);
            }
            indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
            draws.push_back(item);
        }
        // Uploaded once, at the next draw: a job that adds N objects uploads
        // the scene once, not N + 1 times. The shadow map lacks the new
        // geometry: drawn again at the next render.
        geometry_uploaded = false;
        shadow_drawn.reset();
    }

    void upload_albedo(const Image& image) {
        gl::GlName tex = gl::make_texture(GL_TEXTURE_2D);
        const int w = std::max(image.width, 1), h = std::max(image.height, 1);
        std::vector<unsigned char> rgba(std::size_t(w) * std::size_t(h) * 4, 255);
        for (std::size_t p = 0; p < image.pixel_count(); ++p)
            for (int c = 0; c < 4; ++c) {
                const int src = image.channels == 1 ? 0 : (c < image.channels ? c : -1);
                const float v =
                    src < 0 ? 1.0f
                            : image.pixels[p * std::size_t(image.channels) + std::size_t(src)];
                rgba[p * 4 + std::size_t(c)] =
                    (unsigned char)std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f);
            }
        const int levels = 1 + int(std::floor(std::log2(float(std::max(w, h)))));
        // sRGB8: the texture unit decodes glTF's sRGB-encoded base colour to linear.
        glTextureStorage2D(tex.get(), levels, GL_SRGB8_ALPHA8, w, h);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTextureSubImage2D(tex.get(), 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
        glGenerateTextureMipmap(tex.get());
        albedo_bytes += std::size_t(w) * std::size_t(h) * 4 * 4 / 3;
        albedo.push_back(std::move(tex));
    }

    void upload_geometry() {
        vbo = gl::make_buffer();
        ibo = gl::make_buffer();
        glNamedBufferStorage(vbo.get(),
                             GLsizeiptr(std::max<std::size_t>(vertices.size(), 1) * sizeof(Vertex)),
                             vertices.empty() ? nullptr : vertices.data(), 0);
        glNamedBufferStorage(
            ibo.get(), GLsizeiptr(std::max<std::size_t>(indices.size(), 1) * sizeof(unsigned)),
            indices.empty() ? nullptr : indices.data(), 0);
        vao = gl::make_vertex_array();
        const GLuint a = vao.get();
        glVertexArrayVertexBuffer(a, 0, vbo.get(), 0, sizeof(Vertex));
        glVertexArrayElementBuffer(a, ibo.get());
        glEnableVertexArrayAttrib(a, 0);
        glEnableVertexArrayAttrib(a, 1);
        glEnableVertexArrayAttrib(a, 2);
        glEnableVertexArrayAttrib(a, 3);
        glVertexArrayAttribFormat(a, 0, 3, GL_FLOAT, GL_FALSE, offsetof(Vertex, position));
        glVertexArrayAttribFormat(a, 1, 3, GL_FLOAT, GL_FALSE, offsetof(Vertex, normal));
        glVertexArrayAttribFormat(a, 2, 2, GL_FLOAT, GL_FALSE, offsetof(Vertex, uv));
        glVertexArrayAttribFormat(a, 3, 2, GL_FLOAT, GL_FALSE, offsetof(Vertex, uv1));
        for (GLuint i = 0; i < 4; ++i) glVertexArrayAttribBinding(a, i, 0);

        // All draws' material blocks in one buffer, bound by range per draw.
        GLint align = 256;
        glGetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &align);
        draw_stride = GLint((sizeof(DrawUniforms) + std::size_t(align) - 1) / std::size_t(align) *
                            std::size_t(align));
        std::vector<unsigned char> blocks(std::max<std::size_t>(draws.size(), 1) *
                                          std::size_t(draw_stride));
        for (std::size_t i = 0; i < draws.size(); ++i) {
            DrawUniforms d;
            d.base_color = draws[i].base_color;
            d.has_albedo_texture = draws[i].texture >= 0;
            d.dynamic_object = draws[i].dynamic;
            std::memcpy(blocks.data() + i * std::size_t(draw_stride), &d, sizeof d);
        }
        draw_ubo = gl::make_buffer();
        glNamedBufferStorage(draw_ubo.get(), GLsizeiptr(blocks.size()), blocks.data(), 0);
    }

    void make_targets(int w, int h) {
        // Past the GL's largest texture the framebuffer would only say
        // "incomplete"; say which size and what would fit instead.
        GLint largest = 0;
        glGetIntegerv(GL_MAX_TEXTURE_SIZE, &largest);
        const int s = filters_direct_light() ? settings.supersampling : 1;
        if (s * std::max(w, h) > largest)
            throw Error("the frame " + std::to_string(w) + "x" + std::to_string(h) +
                        (s > 1 ? " at supersampling " + std::to_string(s) + " (" +
                                     std::to_string(s * w) + "x" + std::to_string(s * h) + ")"
                               : std::string()) +
                        " is larger than this GL's largest texture, " + std::to_string(largest) +
                        " texels a side; lower --size" + (s > 1 ? " or --supersampling" : ""));
        width = w;
        height = h;
        color = gl::make_texture(GL_TEXTURE_2D);
        glTextureStorage2D(color.get(), 1, GL_RGBA32F, w, h);
        depth = gl::make_texture(GL_TEXTURE_2D);
        glTextureStorage2D(depth.get(), 1, GL_DEPTH_COMPONENT32F, w, h);
        fbo = gl::make_framebuffer();
        glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT0, color.get(), 0);
        glNamedFramebufferTexture(fbo.get(), GL_DEPTH_ATTACHMENT, depth.get(), 0);
        check_framebuffer(fbo.get(), "frame");
        if (filters_direct_light()) {
            // Half floats: direct light is at most a few hundred W/(m^2 sr).
            ss_color = gl::make_texture(GL_TEXTURE_2D);
            glTextureStorage2D(ss_color.get(), 1, GL_RGBA16F, s * w, s * h);
            ss_depth = gl::make_texture(GL_TEXTURE_2D);
            glTextureStorage2D(ss_depth.get(), 1, GL_DEPTH_COMPONENT32F, s * w, s * h);
            ss_fbo = gl::make_framebuffer();
            glNamedFramebufferTexture(ss_fbo.get(), GL_COLOR_ATTACHMENT0, ss_color.get(), 0);
            glNamedFramebufferTexture(ss_fbo.get(), GL_DEPTH_ATTACHMENT, ss_depth.get(), 0);
            check_framebuffer(ss_fbo.get(), "supersampled frame");
            if (!pixel_filter) pixel_filter = std::make_unique<gl::PixelFilter>();
        }
    }

    // Whether the settings ask for the supersampled target and the pixel
    // filter; render() uses them only for frames with direct light or an
    // atlas pack's light (its `filtered`).
    bool filters_direct_light() const {
        return settings.supersampling > 1 || settings.jitter_passes > 1;
    }

    static void check_framebuffer(GLuint f, const std::string& what) {
        const GLenum status = glCheckNamedFramebufferStatus(f, GL_FRAMEBUFFER);
        if (status != GL_FRAMEBUFFER_COMPLETE)
            throw Error("the " + what + " framebuffer is incomplete (GL status " +
                        std::to_string(status) + ")");
    }

    void make_shadow_map() {
        const int size = settings.shadow_map_size;
        shadow_texture = gl::make_texture(GL_TEXTURE_2D);
        glTextureStorage2D(shadow_texture.get(), 1, GL_DEPTH_COMPONENT32F, size, size);
        shadow_fbo = gl::make_framebuffer();
        glNamedFramebufferTexture(shadow_fbo.get(), GL_DEPTH_ATTACHMENT, shadow_texture.get(), 0);
        glNamedFramebufferDrawBuffer(shadow_fbo.get(), GL_NONE);
        check_framebuffer(shadow_fbo.get(), "shadow map");
        const float far_depth[4] = {1, 1, 1, 1};
        shadow_compare_sampler = gl::make_sampler();
        GLuint s = shadow_compare_sampler.get();
        glSamplerParameteri(s, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glSamplerParameteri(s, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glSamplerParameteri(s, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
        glSamplerParameteri(s, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
        glSamplerParameterfv(s, GL_TEXTURE_BORDER_COLOR, far_depth);
        glSamplerParameteri(s, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
        glSamplerParameteri(s, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
        shadow_raw_sampler = gl::make_sampler();
        s = shadow_raw_sampler.get();
        glSamplerParameteri(s, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glSamplerParameteri(s, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glSamplerParameteri(s, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
        glSamplerParameteri(s, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
        glSamplerParameterfv(s, GL_TEXTURE_BORDER_COLOR, far_depth);
    }

    bool has_scene_geometry() const { return scene_min.x <= scene_max.x; }

    // Corner i (0..7) of the box [lo, hi]: bit 0 picks x, bit 1 y, bit 2 z.
    static glm::vec3 box_corner(const glm::vec3& lo, const glm::vec3& hi, int i) {
        return {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
    }

    // What the shadow map covers: the pack's scene, and each added object
    // that comes within the scene's own size of it, as far as that reach.
    // An object added kilometres away stretched one map over the distance,
    // a texel to many metres, and the scene's shadows washed out; it now lies
    // outside the map, drawn lit (the map's border is "no occluder") and
    // casting nothing (docs/runtime.md "Shadows").
    std::pair<glm::vec3, glm::vec3> shadow_bounds() const {
        if (!has_scene_geometry()) return {bounds_min, bounds_max};
        const glm::vec3 size = scene_max - scene_min;
        const float reach = std::max({size.x, size.y, size.z});
        const glm::vec3 near_lo = scene_min - reach, near_hi = scene_max + reach;
        glm::vec3 lo = scene_min, hi = scene_max;
        for (const auto& [object_lo, object_hi] : added_bounds) {
            const glm::vec3 a = glm::max(object_lo, near_lo), b = glm::min(object_hi, near_hi);
            if (a.x > b.x || a.y > b.y || a.z > b.z) continue;  // beyond the reach
            lo = glm::min(lo, a);
            hi = glm::max(hi, b);
        }
        return {lo, hi};
    }

    // The sun's orthographic volume fitted tightly around shadow_bounds().
    void fit_shadow(const glm::vec3& to_sun, SceneFrameUniforms& u) const {
        const auto [box_min, box_max] = shadow_bounds();
        const glm::vec3 center = 0.5f * (box_min + box_max);
        const glm::vec3 up = std::abs(to_sun.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
        const glm::mat4 view = glm::lookAt(center + to_sun, center, up);
        glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
        for (int i = 0; i < 8; ++i) {
            const glm::vec3 v = glm::vec3(view * glm::vec4(box_corner(box_min, box_max, i), 1.0f));
            lo = glm::min(lo, v);
            hi = glm::max(hi, v);
        }
        // Square texels: the larger side sets the world size of one texel.
        const float half = 0.5f * std::max(hi.x - lo.x, hi.y - lo.y) * 1.01f + 1e-3f;
        const glm::vec2 mid(0.5f * (lo.x + hi.x), 0.5f * (lo.y + hi.y));
        const float near_m = -hi.z - 0.01f, far_m = -lo.z + 0.01f;
        const glm::mat4 proj =
            glm::ortho(mid.x - half, mid.x + half, mid.y - half, mid.y + half, near_m, far_m);
        u.light_view_projection = proj * view;
        u.light_normal_matrix =
            glm::mat4(glm::transpose(glm::inverse(glm::mat3(u.light_view_projection))));
        u.shadow_size_texels = float(settings.shadow_map_size);
        u.shadow_texel_world_m = 2.0f * half / float(settings.shadow_map_size);
        u.shadow_depth_range_m = far_m - near_m;
    }

    // Screen packs are drawn at their images' aspect; the other modes at the frame's.
    float view_aspect() const {
        return mode_allows_any_aspect(mode) ? float(width) / float(height)
                                            : float(pack_width) / float(pack_height);
    }

    // The farthest and nearest depth of a box's corners as the camera sees them.
    static std::pair<float, float> depth_range(const glm::mat4& view, const glm::vec3& lo,
                                               const glm::vec3& hi) {
        float farthest = 0.0f, nearest = std::numeric_limits<float>::max();
        for (int i = 0; i < 8; ++i) {
            const float d = -(view * glm::vec4(box_corner(lo, hi, i), 1.0f)).z;
            farthest = std::max(farthest, d);
            nearest = std::min(nearest, d);
        }
        return {farthest, nearest};
    }

    glm::mat4 view_projection() const {
        const glm::mat4 view = glm::inverse(view_world);
        // Far from all geometry; the near plane no closer than the pack's
        // scene's far / 5000 (the depth buffer's precision there): from all
        // geometry, an object added 50 km away put it 10 m out and clipped
        // the whole scene.
        const auto [farthest, nearest] = depth_range(view, bounds_min, bounds_max);
        const float far_m = std::max(farthest * 1.05f, 0.1f);
        const float scene_far_m =
            has_scene_geometry()
                ? std::max(depth_range(view, scene_min, scene_max).first * 1.05f, 0.1f)
                : far_m;
        const float near_m = std::max(nearest * 0.9f, scene_far_m / 5000.0f);
        return glm::perspective(glm::radians(this->view.yfov_deg), view_aspect(), near_m, far_m) *
               view;
    }

    // s(t) L_sky + indirect, added to the direct light by the pack's lookup:
    // one full-screen pass for screen and cubemap packs (their light depends
    // on the pixel alone), the visible geometry again for atlas packs.
    // ndc_shift: the jittered pass's shift of the geometry, in NDC.
    void draw_sky_and_indirect(glm::vec2 ndc_shift = glm::vec2(0.0f)) {
        glEnable(GL_BLEND);
        // Added only where the frame's alpha is 1: 0 marks added objects that
        // the probes lit in the direct pass (docs/probes.md).
        glBlendFuncSeparate(GL_DST_ALPHA, GL_ONE, GL_ZERO, GL_ONE);
        if (indirect.lookup() == IndirectLookup::Atlas) {
            glDepthFunc(GL_LEQUAL);  // the same depths as the direct pass: the front surface only
            glDepthMask(GL_FALSE);
            glUseProgram(atlas_light_program.get());
            draw_geometry(true);
            if (background) background->draw(view_ray(), ndc_shift);  // where no surface was drawn
            glDepthMask(GL_TRUE);
            glDepthFunc(GL_LESS);
        } else {
            glDisable(GL_DEPTH_TEST);
            if (indirect.lookup() == IndirectLookup::Cubemap) {
                glUseProgram(cubemap_light_program.get());
                const glm::mat3 ray = view_ray();
                glProgramUniformMatrix3fv(cubemap_light_program.get(), kViewRayLocation, 1,
                                          GL_FALSE, glm::value_ptr(ray));
            } else {
                glUseProgram(screen_light_program.get());
            }
            glBindVertexArray(empty_vao.get());
            glDrawArrays(GL_TRIANGLES, 0, 3);
            glEnable(GL_DEPTH_TEST);
        }
        glDisable(GL_BLEND);
    }

    // World ray through NDC (x, y) as view_ray * (x, y, 1): the columns are the
    // camera's right and up scaled by tan of the half fields of view, and forward.
    glm::mat3 view_ray() const {
        const float tan_y = std::tan(0.5f * glm::radians(view.yfov_deg));
        const float tan_x = tan_y * view_aspect();
        // Normalized: a glTF camera node may carry a scale.
        return glm::mat3(glm::normalize(glm::vec3(view_world[0])) * tan_x,
                         glm::normalize(glm::vec3(view_world[1])) * tan_y,
                         -glm::normalize(glm::vec3(view_world[2])));
    }

    void draw_geometry(bool with_materials) {
        if (!geometry_uploaded) {
            upload_geometry();
            geometry_uploaded = true;
        }
        glBindVertexArray(vao.get());
        for (std::size_t i = 0; i < draws.size(); ++i) {
            const DrawItem& d = draws[i];
            if (with_materials) {
                glBindBufferRange(GL_UNIFORM_BUFFER, kDrawBinding, draw_ubo.get(),
                                  GLintptr(i) * draw_stride, sizeof(DrawUniforms));
                if (d.texture >= 0)
                    glBindTextureUnit(kAlbedoUnit, albedo[std::size_t(d.texture)].get());
            }
            glDrawElementsBaseVertex(
                GL_TRIANGLES, d.index_count, GL_UNSIGNED_INT,
                reinterpret_cast<const void*>(d.first_index * sizeof(unsigned)), d.base_vertex);
        }
    }
};

Renderer::Renderer(const Pack& pack, const GltfScene& scene, const GltfCamera& camera,
                   RendererSettings settings)
    : impl_(std::make_unique<Impl>(pack, settings)) {
    Impl& m = *impl_;
    if (settings.supersampling < 1 || settings.supersampling > 8)
        throw Error("supersampling " + std::to_string(settings.supersampling) +
                    " is outside 1..8 samples per pixel and axis");
    if (settings.jitter_passes != 1 && settings.jitter_passes != 2 && settings.jitter_passes != 4 &&
        settings.jitter_passes != 8)
        throw Error("jitter passes " + std::to_string(settings.jitter_passes) +
                    " is not 1, 2, 4 or 8");
    if (settings.shadow_map_size < 16 || settings.shadow_map_size > 16384)
        throw Error("shadow map size " + std::to_string(settings.shadow_map_size) +
                    " is outside 16..16384");
    m.camera = camera;
    m.view = view_of_camera(camera);
    m.view_world = camera.world;
    m.mode = pack.mode;
    check_scene_for_mode(pack.mode, scene, "the scene");
    m.pack_width = pack.width;
    m.pack_height = pack.height;
    m.scene_program = gl::make_program(gl::build_program("scene.vert", "scene.frag"));
    m.shadow_program =
        gl::make_program(gl::build_program("shadow_depth.vert", "shadow_depth.frag"));
    m.screen_light_program =
        gl::make_program(gl::build_program("screen_light.vert", "screen_light.frag"));
    m.tonemap_program = gl::make_program(gl::build_program("fullscreen.vert", "tonemap.frag"));
    if (m.indirect.lookup() == IndirectLookup::Cubemap)
        m.cubemap_light_program =
            gl::make_program(gl::build_program("screen_light.vert", "cubemap_light.frag"));
    if (m.indirect.lookup() == IndirectLookup::Atlas)
        m.atlas_light_program =
            gl::make_program(gl::build_program("atlas_light.vert", "atlas_light.frag"));
    if (m.indirect.lookup() == IndirectLookup::Atlas && pack.sky_environment)
        m.background = std::make_unique<gl::AtlasBackground>();
    m.empty_vao = gl::make_vertex_array();
    m.frame_ubo = gl::make_buffer();
    glNamedBufferStorage(m.frame_ubo.get(), sizeof(SceneFrameUniforms), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
    m.albedo_sampler = gl::make_sampler();
    glSamplerParameteri(m.albedo_sampler.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glSamplerParameteri(m.albedo_sampler.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glSamplerParameteri(m.albedo_sampler.get(), GL_TEXTURE_WRAP_S, GL_REPEAT);
    glSamplerParameteri(m.albedo_sampler.get(), GL_TEXTURE_WRAP_T, GL_REPEAT);
    m.timer = gl::make_query();
    m.add_meshes(scene, glm::mat4(1.0f), false);
    m.make_shadow_map();
    const OutputSize size = default_output_size(pack);
    m.make_targets(size.width, size.height);
    if (size.width != pack.width || size.height != pack.height)
        m.indirect.set_linear_filtering(true);
    if (const GLenum e = glGetError(); e != GL_NO_ERROR)
        throw Error("setting up the renderer failed (GL error " + std::to_string(e) + ")");
}

Renderer::~Renderer() = default;

void Renderer::add_object(const DynamicObject& object) {
    const glm::mat4 transform =
        glm::scale(glm::translate(glm::mat4(1.0f), object.position_m), glm::vec3(object.scale));
    impl_->add_meshes(object.scene, transform, true);
}

void Renderer::set_output_size(int width, int height) {
    if (const std::string problem =
            output_size_problem(impl_->mode, impl_->pack_width, impl_->pack_height, width, height);
        !problem.empty())
        throw Error("output size " + problem);
    if (width != impl_->width || height != impl_->height) impl_->make_targets(width, height);
    impl_->indirect.set_linear_filtering(width != impl_->pack_width ||
                                         height != impl_->pack_height);
}

void Renderer::set_view(const glm::vec3& eye_m, const glm::vec3& target_m, float yfov_deg) {
    CameraView v;
    v.eye_m = eye_m;
    v.target_m = target_m;
    v.yfov_deg = yfov_deg;
    set_view(v);
}

void Renderer::set_view(const CameraView& view) {
    check_view_for_mode(impl_->mode, impl_->camera, view);
    impl_->view = view;
    impl_->view_world = camera_to_world(view);
}

const CameraView& Renderer::view() const {
    return impl_->view;
}

int Renderer::width() const {
    return impl_->width;
}
int Renderer::height() const {
    return impl_->height;
}

void Renderer::render(const FrameInputs& inputs,
                      const std::function<void(int done, int passes)>& on_pass) {
    Impl& m = *impl_;
    m.indirect.set_inputs(inputs);
    m.probes.set_inputs(inputs);

    SceneFrameUniforms u;
    u.view_projection = m.view_projection();
    const glm::vec3 to_sun = glm::length(inputs.sun_direction) > 0
                                 ? glm::normalize(inputs.sun_direction)
                                 : glm::vec3(0, 1, 0);
    m.fit_shadow(to_sun, u);
    u.sun_direction = glm::vec4(to_sun, 0.0f);
    u.sun_irradiance = glm::vec4(inputs.sun_irradiance, 0.0f);
    u.camera_position = glm::vec4(glm::vec3(m.view_world[3]), 1.0f);
    u.viewport =
        glm::vec4(float(m.width), float(m.height), 1.0f / float(m.width), 1.0f / float(m.height));
    u.sun_tan_half_angle = std::tan(0.5f * glm::radians(m.settings.sun_angular_diameter_deg));
    u.shadow_filter = int(m.settings.shadow_filter);
    u.pcf_radius_texels = m.settings.pcf_radius_texels;
    u.shadow_bias_texels = m.settings.shadow_bias_texels;
    u.terms = inputs.terms;
    u.specular_strength = m.settings.specular_strength;
    u.specular_exponent = m.settings.specular_exponent;
    glNamedBufferSubData(m.frame_ubo.get(), 0, sizeof u, &u);

    glBeginQuery(GL_TIME_ELAPSED, m.timer.get());
    glBindBufferBase(GL_UNIFORM_BUFFER, kSceneFrameBinding, m.frame_ubo.get());
    glDisable(GL_CULL_FACE);  // two-sided, as the path tracer sees it
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);

    const bool sun_lit =
        (inputs.terms & kLayerDirect) && glm::dot(inputs.sun_irradiance, glm::vec3(1.0f)) > 0.0f;
    // The shadow map is drawn again only when the sun moved or the geometry
    // changed: not for a paused clock, a turning camera or a still's passes.
    if (!m.shadow_drawn || m.shadow_drawn->sun_lit != sun_lit ||
        m.shadow_drawn->light_view_projection != u.light_view_projection) {
        glBindFramebuffer(GL_FRAMEBUFFER, m.shadow_fbo.get());
        glViewport(0, 0, m.settings.shadow_map_size, m.settings.shadow_map_size);
        glClearDepth(1.0);
        glClear(GL_DEPTH_BUFFER_BIT);
        if (sun_lit) {
            glDepthFunc(GL_LESS);
            glEnable(GL_POLYGON_OFFSET_FILL);
            glPolygonOffset(1.5f, 2.0f);  // slope-scaled, on top of the shader's normal offset
            glUseProgram(m.shadow_program.get());
            m.draw_geometry(false);
            glDisable(GL_POLYGON_OFFSET_FILL);
        }
        m.shadow_drawn = Impl::ShadowDrawn{u.light_view_projection, sun_lit};
    }

    // Supersampled only when there is direct light (or an atlas pack's light,
    // looked up per surface point) to filter: the screen-space terms alone
    // are the pack's images at the output's pixels.
    const bool atlas = m.indirect.lookup() == IndirectLookup::Atlas;
    const bool filtered = ((inputs.terms & kLayerDirect) || atlas) && m.filters_direct_light();
    const int ss = filtered ? m.settings.supersampling : 1;
    const int passes = filtered ? m.settings.jitter_passes : 1;
    const bool light_passes = inputs.terms & (kLayerSky | kLayerIndirect);
    const GLuint geometry_fbo = filtered ? m.ss_fbo.get() : m.fbo.get();
    const glm::mat4 view_projection = u.view_projection;
    for (int pass = 0; pass < passes; ++pass) {
        // The pass's samples sit at k + 0.5 - shift in the supersampled
        // target: the geometry moves by `shift` pixels of it.
        const glm::vec2 shift = jitter_shift(passes, pass);
        const glm::vec2 ndc_shift = 2.0f * shift / glm::vec2(ss * m.width, ss * m.height);
        if (passes > 1) {
            u.view_projection =
                glm::translate(glm::mat4(1.0f), glm::vec3(ndc_shift, 0.0f)) * view_projection;
            glNamedBufferSubData(m.frame_ubo.get(), 0, sizeof u.view_projection,
                                 &u.view_projection);
        }
        glBindFramebuffer(GL_FRAMEBUFFER, geometry_fbo);
        glViewport(0, 0, ss * m.width, ss * m.height);
        const float black[4] = {0, 0, 0, 1};  // alpha 1: the light passes add here
        glClearNamedFramebufferfv(geometry_fbo, GL_COLOR, 0, black);
        glClear(GL_DEPTH_BUFFER_BIT);
        glDepthFunc(GL_LESS);
        m.indirect.bind();
        m.probes.bind();
        glBindTextureUnit(kShadowMapUnit, m.shadow_texture.get());
        glBindSampler(kShadowMapUnit, m.shadow_compare_sampler.get());
        glBindTextureUnit(kShadowDepthUnit, m.shadow_texture.get());
        glBindSampler(kShadowDepthUnit, m.shadow_raw_sampler.get());
        glBindSampler(kAlbedoUnit, m.albedo_sampler.get());
        glUseProgram(m.scene_program.get());
        m.draw_geometry(true);
        // An atlas pack's light is looked up per surface point, so it is
        // supersampled with the direct light; screen and cubemap light are
        // images of the pack, added at the output's pixels after the resolve.
        if (filtered && atlas && light_passes) m.draw_sky_and_indirect(ndc_shift);
        if (filtered) {
            gl::FilterPass resolve;
            resolve.shift = shift;
            resolve.weight = 1.0f / float(passes);
            resolve.accumulate = pass > 0;
            m.pixel_filter->resolve(m.ss_color.get(), ss, m.fbo.get(), m.width, m.height, resolve);
        }
        if (on_pass) {
            glFinish();
            on_pass(pass + 1, passes);
        }
    }
    if (passes > 1)
        glNamedBufferSubData(m.frame_ubo.get(), 0, sizeof view_projection, &view_projection);
    if (light_passes && !(filtered && atlas)) m.draw_sky_and_indirect();
    glEndQuery(GL_TIME_ELAPSED);
    m.timer_pending = true;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

namespace {

// RGBA float texture -> RGB image, row 0 at the top (GL's row 0 is the bottom).
Image read_rgb(GLuint texture, int w, int h) {
    std::vector<float> rgba(std::size_t(w) * std::size_t(h) * 4);
    glGetTextureImage(texture, 0, GL_RGBA, GL_FLOAT, GLsizei(rgba.size() * sizeof(float)),
                      rgba.data());
    Image out(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                out.at(x, y, c) =
                    rgba[(std::size_t(h - 1 - y) * std::size_t(w) + std::size_t(x)) * 4 +
                         std::size_t(c)];
    return out;
}

}  // namespace

Image Renderer::read_linear() const {
    return read_rgb(impl_->color.get(), impl_->width, impl_->height);
}

void Renderer::draw_display(unsigned framebuffer, int width, int height, float exposure) const {
    const Impl& m = *impl_;
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glViewport(0, 0, width, height);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(m.tonemap_program.get());
    glUniform1f(0, exposure);
    glUniform2f(1, float(m.width) / float(width), float(m.height) / float(height));
    glBindTextureUnit(kLinearImageUnit, m.color.get());
    glBindSampler(kLinearImageUnit, 0);
    glBindVertexArray(m.empty_vao.get());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glEnable(GL_DEPTH_TEST);
}

Image Renderer::read_display(float exposure) const {
    const Impl& m = *impl_;
    if (m.display_w != m.width || m.display_h != m.height) {
        m.display_color = gl::make_texture(GL_TEXTURE_2D);
        glTextureStorage2D(m.display_color.get(), 1, GL_RGBA32F, m.width, m.height);
        m.display_fbo = gl::make_framebuffer();
        glNamedFramebufferTexture(m.display_fbo.get(), GL_COLOR_ATTACHMENT0, m.display_color.get(),
                                  0);
        Impl::check_framebuffer(m.display_fbo.get(), "display");
        m.display_w = m.width;
        m.display_h = m.height;
    }
    draw_display(m.display_fbo.get(), m.width, m.height, exposure);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return read_rgb(m.display_color.get(), m.width, m.height);
}

std::size_t Renderer::indirect_texture_bytes() const {
    return impl_->indirect.texture_bytes();
}

std::size_t Renderer::texture_bytes() const {
    const Impl& m = *impl_;
    const std::size_t shadow =
        std::size_t(m.settings.shadow_map_size) * std::size_t(m.settings.shadow_map_size) * 4;
    const std::size_t frame = std::size_t(m.width) * std::size_t(m.height) * (16 + 4);
    const std::size_t ss = std::size_t(m.settings.supersampling);
    const std::size_t supersampled =
        m.filters_direct_light()
            ? ss * ss * std::size_t(m.width) * std::size_t(m.height) * (8 + 4) +
                  m.pixel_filter->texture_bytes()
            : 0;
    return supersampled + m.indirect.texture_bytes() + shadow + frame + m.albedo_bytes;
}

const IndirectLight& Renderer::indirect() const {
    return impl_->indirect;
}

double Renderer::last_gpu_ms() const {
    if (!impl_->timer_pending) return 0.0;
    GLuint64 ns = 0;
    glGetQueryObjectui64v(impl_->timer.get(), GL_QUERY_RESULT, &ns);
    return double(ns) * 1e-6;
}

}  // namespace sunlapse
