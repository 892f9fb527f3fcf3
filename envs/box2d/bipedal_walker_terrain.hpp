// BipedalWalker's terrain and cloud generation: Gymnasium bipedal_walker.py
// _generate_terrain (lines 283-408) and _generate_clouds (lines 410-429) at commit 3f0476a8c.
//
// Pure geometry and random draws, no Box2D: the physics builds bodies from this description in
// the order Gymnasium creates them (the obstacle polygons during the terrain loop, then the 199
// ground edges). Every draw is made from np_random in Gymnasium's order, so the generator's
// state afterwards is the one Gymnasium has when it creates the hull.
#pragma once
#include <array>
#include <vector>

#include "envs/rng/generator.hpp"

namespace erts::envs::box2d {

// Constants of bipedal_walker.py lines 32-54 (lengths in Box2D metres, i.e. pixels / SCALE).
namespace walker {
inline constexpr double kFps = 50;
inline constexpr double kScale = 30.0;
inline constexpr double kMotorsTorque = 80;
inline constexpr double kSpeedHip = 4;
inline constexpr double kSpeedKnee = 6;
inline constexpr double kLidarRange = 160 / kScale;
inline constexpr double kInitialRandom = 5;
inline constexpr double kLegDown = -8 / kScale;
inline constexpr double kLegW = 8 / kScale, kLegH = 34 / kScale;
inline constexpr double kViewportW = 600, kViewportH = 400;
inline constexpr double kTerrainStep = 14 / kScale;
inline constexpr int kTerrainLength = 200;  // in steps
inline constexpr double kTerrainHeight = kViewportH / kScale / 4;
inline constexpr int kTerrainGrass = 10;
inline constexpr int kTerrainStartpad = 20;
inline constexpr double kFriction = 2.5;
}  // namespace walker

struct WalkerTerrain {
  using Quad = std::array<std::array<double, 2>, 4>;
  std::vector<Quad> polygons;             // stumps, pit walls, stairs, in creation order
  std::vector<double> x, y;               // kTerrainLength ground points; edges join neighbours
};

// _generate_terrain(hardcore) followed by _generate_clouds() (whose 110 draws are consumed and
// discarded: clouds are only drawn on screen).
WalkerTerrain generate_walker_terrain(rng::Generator& np_random, bool hardcore);

}  // namespace erts::envs::box2d
