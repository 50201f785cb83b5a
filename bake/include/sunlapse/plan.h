// Planning a day: from a bake spec to the manifest's frames, each with the
// sun's apparent position, its clear-sky irradiance and the sky's scale
// (sunlapse/sun.h). `sunlapse plan` writes the result; `sunlapse bake` starts
// from it.
#pragma once

#include <string>
#include <vector>

#include "sunlapse/manifest.h"
#include "sunlapse/spec.h"
#include "sunlapse/sun.h"

namespace sunlapse {

// The sun at a local clock minute of a date at a place: a manifest frame's
// sun fields (elevation, azimuth, direction, irradiance, sky scale; index 0,
// no files). The only place that turns a minute into the planned sun: the
// planner's frames and the importer's exact sun table (atlas_import.h).
ManifestFrame planned_sun(const Location& where, const CivilDate& date, int minute);

// The sun for one frame at a local clock minute of the spec's date.
ManifestFrame plan_frame(const BakeSpec& spec, int index, int minute);

// The whole manifest as `plan` writes it: the spec's essentials, its hash,
// the sky at scale 1, and one frame per step (bake fields left empty).
Manifest plan_day(const BakeSpec& spec);

// Things a user should hear about: polar night (the sun never rises on the
// date), or no frame with the sun up in the chosen minutes.
std::vector<std::string> plan_warnings(const BakeSpec& spec, const Manifest& manifest);

}  // namespace sunlapse
