#include "gl/probe_light.h"

#include <vector>

#include "sunlapse/probe_field.h"

namespace sunlapse {

ProbeLight::ProbeLight(const Pack& pack) {
    timing_.keyframe_minutes = pack.keyframe_minutes;
    timing_.sun = pack.sun;
    timing_.probes = pack.probes;
    SunlapseProbeUniforms u;
    if (timing_.probes) {
        const PackProbes& p = *timing_.probes;
        u.origin = glm::vec4(p.origin, 1.0f);
        u.spacing_m = glm::vec4(p.spacing_m, 0.0f);
        u.counts = glm::ivec4(p.counts[0], p.counts[1], p.counts[2], 0);
        probe_count_ = p.count();
    }
    buffer_ = gl::make_buffer();
    glNamedBufferStorage(buffer_.get(), sizeof u, &u, 0);
    // Always a texture, so the include's sampler is complete without probes too.
    texture_ = gl::make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(texture_.get(), 1, GL_RGBA32F, 2 * kProbeShCoefficients, probe_count_);
    glTextureParameteri(texture_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(texture_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    if (!timing_.probes) {
        const std::vector<float> zeros(std::size_t(2 * kProbeShCoefficients) * 4, 0.0f);
        glTextureSubImage2D(texture_.get(), 0, 0, 0, 2 * kProbeShCoefficients, 1, GL_RGBA, GL_FLOAT,
                            zeros.data());
    }
}

void ProbeLight::set_inputs(const FrameInputs& inputs) {
    if (!timing_.probes || uploaded_minute_ == inputs.minute) return;
    const ProbeField field = probe_field_at(timing_, inputs.minute);
    const std::size_t row = std::size_t(2 * kProbeShCoefficients) * 4;
    std::vector<float> texels(row * std::size_t(probe_count_), 0.0f);
    for (int p = 0; p < probe_count_; ++p)
        for (int i = 0; i < kProbeShCoefficients; ++i)
            for (int c = 0; c < 3; ++c) {
                texels[std::size_t(p) * row + std::size_t(i) * 4 + std::size_t(c)] =
                    field.indirect[std::size_t(p)][std::size_t(i)][c];
                texels[std::size_t(p) * row + std::size_t(kProbeShCoefficients + i) * 4 +
                       std::size_t(c)] = field.sky[std::size_t(p)][std::size_t(i)][c];
            }
    // Alpha of texel (0, p): the probe's validity (probe_field.h).
    for (int p = 0; p < probe_count_; ++p)
        texels[std::size_t(p) * row + 3] = field.valid[std::size_t(p)];
    glTextureSubImage2D(texture_.get(), 0, 0, 0, 2 * kProbeShCoefficients, probe_count_, GL_RGBA,
                        GL_FLOAT, texels.data());
    uploaded_minute_ = inputs.minute;
}

void ProbeLight::bind() const {
    glBindBufferBase(GL_UNIFORM_BUFFER, kProbeBinding, buffer_.get());
    glBindTextureUnit(kProbeShUnit, texture_.get());
    glBindSampler(kProbeShUnit, 0);
}

}  // namespace sunlapse
