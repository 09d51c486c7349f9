#pragma once
// Gallery of the agent kinds: each kind rendered alone, mid-stride, in three-quarter view by a
// Kinect-like sensor (640 × 480, fovy 45.6°, 1.2 m high, looking slightly down), for the docs
// and for looking at the body plans (crowds/body.h).

#include <filesystem>

#include "crowds/agent.h"
#include "sim/world.h"

namespace crowdbench::apps {

/// The world of the gallery picture of `kind`: an open hall, the sensor at the origin, one
/// agent (id 1) 3 m ahead. Advance it by `*advance_s` (> 0) to put the agent mid-stride.
sim::WorldConfig GalleryWorld(crowds::AgentKind kind, double* advance_s);

/// The same for a person in `pose` (docs/poses.md): walking or running poses mid-stride, the
/// others standing at the spot facing the same way; a sitting person gets a 0.45 m stool.
sim::WorldConfig PoseGalleryWorld(crowds::Pose pose, double* advance_s);

/// Renders every kind and every pose and writes kind_<name>.png and pose_<name>.png (the agent
/// cropped from the colour image), kinds.png and poses.png (contact sheets, labelled) into out_dir, staged like a run's folder
/// (an earlier gallery there is replaced only with `force`).
/// @throws Error when rendering or writing fails; Interrupted on SIGINT / SIGTERM.
void WriteKindGallery(const std::filesystem::path& out_dir, bool force);

}  // namespace crowdbench::apps
