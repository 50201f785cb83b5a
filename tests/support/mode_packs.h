// Packs of the cubemap and atlas modes for the CLI and viewer tests, made
// without a bake: the indirect light is the mean image alone, 1 + the sixth
// of the image a row is in (a cubemap strip's face i: 1 + i; an atlas: bands
// down its v), the sky 0.1, so turning or moving the camera changes what is seen.
#pragma once

#include <filesystem>
#include <string>

#include "sunlapse/pack.h"
#include "tiny_scene.h"

namespace sunlapse::test {

inline Pack banded_mode_pack(const std::string& mode, int w, int h,
                             const std::filesystem::path& scene) {
    Pack p = tiny_pack(w, h, 2, scene);
    p.mode = mode;
    for (Image* im : {&p.basis[0], &p.basis[1], &*p.mean, &p.sky})
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c)
                    im->at(x, y, c) = im == &*p.mean ? 1.0f + float(6 * y / h)
                                      : im == &p.sky ? 0.1f
                                                     : 0.0f;
    return p;
}

}  // namespace sunlapse::test
