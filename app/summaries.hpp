#pragma once
// What `air info` and `air play` say about a recording, as text and as JSON.
#include <nlohmann/json.hpp>
#include <ostream>

#include "recording/player.hpp"

namespace air::app {

/// Manifest and index facts (no image is decoded): cameras, frame counts, sizes, time spans,
/// motors, rig.
nlohmann::json recordingJson(const rec::Player& player);
void printRecording(std::ostream& out, const rec::Player& player);

/// Time span of a camera's frames in seconds (first to last depth time, else color time).
double cameraSpanSeconds(const std::vector<rec::FrameIndex>& frames);

}  // namespace air::app
