// IndirectLight: the pack on the GPU (see renderer.h).
#include <algorithm>
#include <cstdint>
#include <string>

#include "gl/gl_program.h"
#include "sunlapse/cubemap.h"
#include "sunlapse/error.h"
#include "sunlapse/lookup_modes.h"
#include "sunlapse/reconstruct.h"
#include "sunlapse/renderer.h"
#include "sunlapse/weights.h"

namespace sunlapse {

struct IndirectLight::Impl {
    IndirectLookup lookup = IndirectLookup::ScreenPca;
    Pack timing;            // the pack without its images: keyframes, coefficients, sun table
    int basis_layers = 0;   // K (+1 with a mean) in ScreenPca, T in ScreenTwoFrame
    int packed_layers = 0;  // ScreenPca: ceil(3 basis_layers / 8)
    bool has_mean = false;
    bool bilinear = false;
    gl::GlName layers, packed, sky, sky_environment, buffer, sampler;
    std::size_t bytes = 0;
    SunlapseIndirectUniforms uniforms;
};

namespace {

// Half floats: the pack stores halves, so the upload loses nothing. RGBA,
// not RGB: GPUs pad RGB16F to 8 bytes anyway, so this is what it costs.
constexpr GLenum kTexelFormat = GL_RGBA16F;
constexpr std::size_t kBytesPerTexel = 8;

std::vector<float> rgba_of(const Image& image) {
    std::vector<float> rgba(image.pixel_count() * 4, 0.0f);
    for (std::size_t p = 0; p < image.pixel_count(); ++p)
        for (int c = 0; c < 3; ++c)
            rgba[p * 4 + c] = image.pixels[p * std::size_t(image.channels) + std::size_t(c)];
    return rgba;
}

// The packed-halves layout of sunlapse_indirect.glsl: slot j = 3 l + c of
// every pixel, 8 slots per RGBA32UI texel.
void upload_packed(GLuint texture, const std::vector<const Image*>& layers, int packed_layers) {
    const int w = layers.front()->width, h = layers.front()->height;
    const std::size_t n = std::size_t(w) * std::size_t(h);
    const int slots = 3 * int(layers.size());
    std::vector<std::uint32_t> texels(n * 4);
    for (int p = 0; p < packed_layers; ++p) {
        std::fill(texels.begin(), texels.end(), 0u);
        for (int s = 0; s < kHalvesPerTexel; ++s) {
            const int j = p * kHalvesPerTexel + s;
            if (j >= slots) break;
            const Image& image = *layers[std::size_t(j / 3)];
            const int c = j % 3;
            for (std::size_t i = 0; i < n; ++i) {
                const std::uint32_t bits =
                    half_bits(image.pixels[i * std::size_t(image.channels) + std::size_t(c)]);
                texels[i * 4 + std::size_t(s / 2)] |= bits << (16 * (s % 2));
            }
        }
        glTextureSubImage3D(texture, 0, 0, 0, p, w, h, 1, GL_RGBA_INTEGER, GL_UNSIGNED_INT,
                            texels.data());
    }
}

void upload_layer(GLuint texture, int layer, const Image& image) {
    glTextureSubImage3D(texture, 0, 0, 0, layer, image.width, image.height, 1, GL_RGBA, GL_FLOAT,
                        rgba_of(image).data());
}

}  // namespace

IndirectLight::IndirectLight(const Pack& pack, IndirectLookup lookup)
    : impl_(std::make_unique<Impl>()) {
    if (pack.width <= 0 || pack.height <= 0) throw Error("the pack has no image size");
    if (pack.mode == "cubemap" && pack.height != kCubeFaces * pack.width)
        throw Error("the cubemap pack is " + size_text(pack) +
                    "; a cubemap strip is N x 6N (six N x N faces)");
    Impl& m = *impl_;
    // Cubemap and atlas packs share ScreenPca's packed basis; only the texel
    // the shader computes differs.
    m.lookup = lookup_for_pack(pack, lookup);
    lookup = m.lookup;
    m.has_mean = pack.mean.has_value();
    m.timing.keyframe_minutes = pack.keyframe_minutes;
    m.timing.coefficients = pack.coefficients;
    m.timing.sun = pack.sun;
    m.timing.basis.resize(pack.basis.size());  // components() counts these; no pixels kept

    std::vector<Image> layer_images;
    const bool pca = lookup != IndirectLookup::ScreenTwoFrame;
    if (pca) {
        m.basis_layers = pack.components() + (m.has_mean ? 1 : 0);
        if (m.basis_layers > kMaxIndirectLayers)
            throw Error("the pack has " + std::to_string(pack.components()) +
                        " components; the runtime takes at most " +
                        std::to_string(kMaxIndirectLayers - 1));
    } else {
        m.basis_layers = pack.keyframes();
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    // Both arrays exist in both modes (the shader declares both); the unused one is 1x1.
    m.layers = gl::make_texture(GL_TEXTURE_2D_ARRAY);
    m.packed = gl::make_texture(GL_TEXTURE_2D_ARRAY);
    m.packed_layers = (3 * m.basis_layers + kHalvesPerTexel - 1) / kHalvesPerTexel;
    glTextureStorage3D(m.layers.get(), 1, kTexelFormat, pca ? 1 : pack.width, pca ? 1 : pack.height,
                       pca ? 1 : std::max(m.basis_layers, 1));
    glTextureStorage3D(m.packed.get(), 1, GL_RGBA32UI, pca ? pack.width : 1, pca ? pack.height : 1,
                       pca ? std::max(m.packed_layers, 1) : 1);
    // Integer textures are incomplete (read as 0) under any filtering but nearest.
    glTextureParameteri(m.packed.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(m.packed.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    if (pca) {
        std::vector<const Image*> images;
        for (const Image& b : pack.basis) images.push_back(&b);
        if (m.has_mean) images.push_back(&*pack.mean);
        if (!images.empty()) upload_packed(m.packed.get(), images, m.packed_layers);
    } else {
        // The paper's path keeps every keyframe's full indirect image.
        const int T = pack.keyframes();
        for (int t = 0; t < T; ++t) {
            std::vector<float> column(std::size_t(pack.components()));
            for (int k = 0; k < pack.components(); ++k)
                column[std::size_t(k)] = pack.coefficients[std::size_t(k) * T + t];
            upload_layer(m.layers.get(), t, indirect_from_weights(pack, column));
        }
    }
    m.sky = gl::make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(m.sky.get(), 1, kTexelFormat, pack.width, pack.height);
    glTextureSubImage2D(m.sky.get(), 0, 0, 0, pack.width, pack.height, GL_RGBA, GL_FLOAT,
                        rgba_of(pack.sky).data());
    // Atlas packs' background (the include's sunlapse_sky_environment()): 32-bit
    // floats so that the lookup is the CPU's (the pack stores halves). Without
    // one, a black 1 x 6 strip, so that the function is defined (0) for any pack.
    {
        const Image none(1, kCubeFaces, 3, 0.0f);
        const Image& strip = pack.sky_environment ? *pack.sky_environment : none;
        m.sky_environment = gl::make_texture(GL_TEXTURE_2D);
        glTextureStorage2D(m.sky_environment.get(), 1, GL_RGBA32F, strip.width, strip.height);
        glTextureSubImage2D(m.sky_environment.get(), 0, 0, 0, strip.width, strip.height, GL_RGBA,
                            GL_FLOAT, rgba_of(strip).data());
        if (pack.sky_environment) m.bytes += strip.pixel_count() * 16;
    }
    m.sampler = gl::make_sampler();
    set_linear_filtering(false);
    glSamplerParameteri(m.sampler.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glSamplerParameteri(m.sampler.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    const std::size_t pixels = std::size_t(pack.width) * std::size_t(pack.height);
    m.bytes += pixels * kBytesPerTexel +  // the sky
               (pca ? pixels * 16 * std::size_t(m.packed_layers)
                    : pixels * kBytesPerTexel * std::size_t(m.basis_layers));

    m.buffer = gl::make_buffer();
    glNamedBufferStorage(m.buffer.get(), sizeof(SunlapseIndirectUniforms), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
    m.uniforms.lookup = int(lookup);
    if (const GLenum e = glGetError(); e != GL_NO_ERROR)
        throw Error("uploading the pack to the GPU failed (GL error " + std::to_string(e) + "; " +
                    size_text(pack) + " x " + std::to_string(m.basis_layers) + " layers)");
    set_minute(pack.keyframe_minutes.empty() ? 0.0 : pack.keyframe_minutes.front());
}

IndirectLight::~IndirectLight() = default;

void IndirectLight::set_minute(double minute) {
    set_inputs(frame_inputs_at(impl_->timing, minute));
}

void IndirectLight::set_inputs(const FrameInputs& inputs) {
    Impl& m = *impl_;
    SunlapseIndirectUniforms& u = m.uniforms;
    u = SunlapseIndirectUniforms{};
    u.lookup = int(m.lookup);
    u.sky_scale = inputs.sky_scale;
    const std::vector<int>& keys = m.timing.keyframe_minutes;
    if (m.lookup != IndirectLookup::ScreenTwoFrame) {
        const int K = int(m.timing.basis.size());
        if (int(inputs.weights.size()) != K)
            throw Error("IndirectLight: " + std::to_string(inputs.weights.size()) +
                        " weights for a pack of " + std::to_string(K) + " components");
        // The mean is one more layer, at the mean's weight (as indirect_from_weights).
        for (int j = 0; j < 3 * m.basis_layers; ++j) {
            const int l = j / 3;
            u.slot_weights[j / 4][j % 4] =
                l < K ? inputs.weights[std::size_t(l)] : inputs.mean_weight;
        }
        u.layer_count = m.basis_layers;
        u.packed_layers = m.packed_layers;
        u.bilinear = m.bilinear;
    } else if (const KeyframeBlend blend = keyframe_blend_at(keys, m.timing.sun, inputs.minute);
               blend.before >= 0 || blend.after >= 0) {
        // The paper's eq. 3 with non-uniform keyframes: the two around the
        // minute, or one and a dark sample (frame -1, black) at a night's edge,
        // exactly as weights_at() blends the coefficients.
        u.frame_a = blend.before;
        u.frame_b = blend.after;
        u.frame_alpha = float(blend.a);
        u.layer_count = m.basis_layers;
    }
    glNamedBufferSubData(m.buffer.get(), 0, sizeof u, &u);
}

void IndirectLight::bind() const {
    glBindBufferBase(GL_UNIFORM_BUFFER, kIndirectBinding, impl_->buffer.get());
    glBindTextureUnit(kIndirectArrayUnit, impl_->layers.get());
    glBindSampler(kIndirectArrayUnit, impl_->sampler.get());
    glBindTextureUnit(kIndirectPackedUnit, impl_->packed.get());
    glBindSampler(kIndirectPackedUnit, 0);
    glBindTextureUnit(kSkyUnit, impl_->sky.get());
    glBindSampler(kSkyUnit, impl_->sampler.get());
    glBindTextureUnit(kSkyEnvironmentUnit, impl_->sky_environment.get());
    glBindSampler(kSkyEnvironmentUnit, 0);  // texelFetch only
}

void IndirectLight::set_linear_filtering(bool linear) {
    impl_->bilinear = linear;
    impl_->uniforms.bilinear = linear;
    if (impl_->buffer.get())
        glNamedBufferSubData(impl_->buffer.get(), 0, sizeof impl_->uniforms, &impl_->uniforms);
    const GLint filter = linear ? GL_LINEAR : GL_NEAREST;
    glSamplerParameteri(impl_->sampler.get(), GL_TEXTURE_MIN_FILTER, filter);
    glSamplerParameteri(impl_->sampler.get(), GL_TEXTURE_MAG_FILTER, filter);
}

IndirectLookup IndirectLight::lookup() const {
    return impl_->lookup;
}
std::size_t IndirectLight::texture_bytes() const {
    return impl_->bytes;
}
const SunlapseIndirectUniforms& IndirectLight::uniforms() const {
    return impl_->uniforms;
}

std::string IndirectLight::glsl_include() {
    return gl::shader_source("sunlapse_indirect.glsl");
}

}  // namespace sunlapse
