// The importer's closed-loop judge of a bake, rebuilt as import.cpp builds
// it: usable = rendered and sun up, the default viewing conditions
// (default_fov_degrees), each frame judged beyond its noise band when it has
// a noise image. For tests that judge a pack the way the loop did; only for
// bakes imported without denoising (the judge reads the frames as baked).
#pragma once

#include <filesystem>
#include <vector>

#include "sunlapse/bake_reader.h"
#include "sunlapse/composite_judge.h"
#include "sunlapse/import.h"

namespace sunlapse::test {

struct LoopJudge {
    LoopJudge(const std::filesystem::path& bake_dir, long max_failing_pixels)
        : bake(read_bake(bake_dir)),
          usable(usable_frames(bake)),
          judge(bake, bake.indirect, usable, options(bake, max_failing_pixels), &bake.noise) {}
    // The judge points into bake and usable.
    LoopJudge(const LoopJudge&) = delete;
    LoopJudge& operator=(const LoopJudge&) = delete;

    double minute(int t) const { return bake.manifest.frames[std::size_t(t)].minute; }

    Bake bake;
    std::vector<bool> usable;
    CompositeJudge judge;

  private:
    static std::vector<bool> usable_frames(const Bake& bake) {
        std::vector<bool> out;
        for (std::size_t t = 0; t < bake.manifest.frames.size(); ++t)
            out.push_back(bake.rendered[t] && bake.manifest.frames[t].sun_up());
        return out;
    }
    static JudgeOptions options(const Bake& bake, long max_failing_pixels) {
        JudgeOptions o;
        o.metric.fov_degrees = default_fov_degrees(bake.manifest.width);
        o.max_failing_pixels = max_failing_pixels;
        return o;
    }
};

}  // namespace sunlapse::test
