#pragma once
// What the virtual rig's RGB-D cameras claim about themselves (design.md §6, "Truth and
// factory"): the factory model a real device reports, off the truth by FactoryErrors' sizes.
// The truth renders; the factory model is all a virtual camera tells through
// RgbdSource::intrinsics(), as a real one tells only its firmware's model.
#include <cstdint>

#include "ports/frames.hpp"
#include "sim/scene.hpp"

namespace air::sim {

/// Which camera's errors are drawn (each camera has its own).
enum class FactoryCamera : std::uint64_t { Front = 1, Rear = 2 };

/// The factory model of a camera whose truth is `truth`: every focal length, principal point,
/// k1, k2 and color_from_depth off by its size in `sizes` times a factor uniform in [0.5, 1],
/// sign (or direction) random; drawn from (seed, camera) alone, so one camera's factory model is
/// the same in every scene for one seed. The rear camera's sizes are `rear_scale` times larger.
RgbdIntrinsics factoryModel(const RgbdIntrinsics& truth, const FactoryErrors& sizes,
                            std::uint64_t seed, FactoryCamera camera);

/// What a camera of scene `scene` reports with seed `seed`: factoryModel() when the scene's
/// imperfections have factory_models on, else the truth.
RgbdIntrinsics reportedIntrinsics(const SceneDescription& scene, std::uint64_t seed,
                                  FactoryCamera camera);

}  // namespace air::sim
