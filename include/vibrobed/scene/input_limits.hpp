// Bounds on everything an input file or the command line can make vibrobed
// allocate or compute (docs/RELIABILITY.md, "Input limits"). Every one is
// enforced while parsing, before any case is planned, with a one-line message
// that names the limit.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vibrobed::scene {

// TOML text (scene and campaign files, and --set values).
inline constexpr std::size_t kMaxInputBytes = std::size_t{1} << 20;  // 1 MiB per file
inline constexpr int kMaxNestingDepth = 32;                          // tables, dotted keys, arrays and inline tables
inline constexpr int kMaxKeys = 10000;                               // key = value entries and [table] headers per file
inline constexpr std::size_t kMaxKeyLength = 100;

// Strings.
inline constexpr std::size_t kMaxNameLength = 200;   // scene.name, campaign.name
inline constexpr std::size_t kMaxPathLength = 4096;  // campaign.scene, campaign.output

// Campaigns.
inline constexpr std::int64_t kMaxCases = 100000;  // grid points x replicas
inline constexpr std::int64_t kMaxAxisValues = 10000;

// Numbers: every float of a scene is 0 or of magnitude in [kMinMagnitude, kMaxMagnitude] (paper units).
inline constexpr double kMinMagnitude = 1e-12;
inline constexpr double kMaxMagnitude = 1e12;

// One case.
inline constexpr double kMaxStepsPerCase = 1e9;      // settling + pre-shake + run
inline constexpr double kMinStepsPerPeriod = 10;     // the drive period must be resolved
inline constexpr double kMaxWallSubParticles = 1e5;  // vessel, extension and tube discs
inline constexpr double kMaxFlowCells = 1e6;         // flow grid cells (vessel area / grain size^2)
inline constexpr std::size_t kMaxSnapshotPhases = 1000;
inline constexpr double kMaxSnapshotValues = 1e8;  // snapshot frames x sub-particles

// Command line.
inline constexpr double kMaxGraceSeconds = 86400;
inline constexpr double kMaxProgressIntervalSeconds = 86400;

}  // namespace vibrobed::scene
