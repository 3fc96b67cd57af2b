// What `tfsi check` reports about a scene beyond the config's validity: per body its particles, their volume
// against the shape's, the repairs made to its surfaces, and for deformable bodies their contact with each
// wall (a body that floats free of the wall or pierces it gets a warning naming the gap or the depth).
#pragma once

#include "tfsi/config/run_config.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace tfsi::engine {

struct WallContact {
  std::string wall;
  std::size_t anchors = 0;         // anchor particles of the wall
  double nearest = 0;              // distance from the body's particles to the nearest anchor, m (one d_p: touching)
  std::size_t beyond_wall = 0;     // body particles outside the wall's fluid_region
  double depth = 0;                // how far the deepest of them lies beyond the fluid, m
};

struct BodyCheck {
  std::string name;
  config::BodyKind kind = config::BodyKind::Static;
  std::size_t particles = 0;
  double particle_volume = 0;             // particles x d_p^3, m^3
  std::optional<double> shape_volume;     // exact for box, sphere, cylinder; enclosed volume of a surface
  std::string surface_repairs;            // of the body's own surface, "" if it is none
  std::vector<WallContact> walls;         // deformable bodies only
};

struct SceneCheck {
  double spacing = 0;
  std::vector<BodyCheck> bodies;
  std::vector<std::string> warnings;
};

SceneCheck check_scene(const config::RunConfig& config);
// The report as lines of text ("  body ...", "warning: ...").
std::string format_scene_check(const SceneCheck& check);

}  // namespace tfsi::engine
