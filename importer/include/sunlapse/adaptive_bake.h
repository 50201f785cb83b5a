// `sunlapse bake SPEC -o DIR --adaptive`: render only the frames the paper's
// bisection asks for (keyframes.h adaptive_bake()). The sky and each sunlit
// run's two ends first, then level by level the middle frame of every open
// interval; an interval is accepted when its middle frame, linearly
// interpolated from its ends, is invisible to the importer's judge (tone-mapped
// composites, one exposure, Yee's metric at the importer's default viewing
// conditions). The exposure is fixed once the first middle frames (near solar
// noon) are in: the smallest auto_exposure() of the frames rendered by then.
// Night frames are not rendered (no sun, no light with the sky off). Frames
// not rendered keep empty file names in the manifest, which `sunlapse import`
// reads as "not rendered": interpolated, not judged.
#pragma once

#include <vector>

#include "sunlapse/bake.h"
#include "sunlapse/import.h"

namespace sunlapse {

struct AdaptiveBakeSummary {
    int frame_count = 0;        // frames in the plan
    std::vector<int> rendered;  // frames rendered (or already valid), in time order
};

AdaptiveBakeSummary run_adaptive_bake(const BakeOptions& options,
                                      const MaxFailing& max_failing = {});

}  // namespace sunlapse
