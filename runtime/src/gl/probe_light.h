// The pack's irradiance probes on the GPU, for shaders/sunlapse_probes.glsl
// (docs/probes.md). Private to sunlapse_gl; the renderer owns one.
#pragma once

#include <optional>

#include "gl/gl_program.h"
#include "sunlapse/frame_inputs.h"
#include "sunlapse/pack.h"
#include "sunlapse/uniforms.h"

namespace sunlapse {

class ProbeLight {
  public:
    // Keeps what the probes need from the pack (no basis images of the scene).
    explicit ProbeLight(const Pack& pack);

    bool present() const { return bool(timing_.probes); }
    // Per frame: the probes' SH at inputs.minute (probe_field_at) into the
    // texture when the minute changed; 18 x P texels, a few kilobytes.
    void set_inputs(const FrameInputs& inputs);
    // The uniform block and the texture where the include expects them.
    void bind() const;

  private:
    Pack timing_;  // keyframes, sun table and probes only
    std::optional<double> uploaded_minute_;
    int probe_count_ = 1;
    gl::GlName texture_, buffer_;
};

}  // namespace sunlapse
