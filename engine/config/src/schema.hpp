#pragma once
// Declarative schema of the run config (private to tfsi_config). Every key is declared once, in
// schema.cpp, with its type, presence/default, allowed range or choices, unit and doc string; the
// validator, the defaults and docs/config.md all come from these declarations.

#include "tfsi/geometry/surface.hpp"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tfsi::config::detail {

enum class ValueType { Integer, Number, String, StringList, Vector3, Map, MapList, Shape, ShapeList };
enum class Presence { Required, Default, Optional };

struct Range {
  double lo = 0.0, hi = 0.0;
  bool has_lo = false, has_hi = false;
  bool lo_open = false, hi_open = false;
};

// The entry is active only when the sibling key `key` has one of `values`.
struct Condition {
  std::string key;
  std::vector<std::string> values;
};

struct Entry {
  std::string section;  // "" (top level), "run", "bodies[]", "shape", ...
  std::string name;
  ValueType type = ValueType::Number;
  Presence presence = Presence::Optional;
  std::string default_yaml;  // YAML text of the default (Presence::Default)
  std::string default_doc;   // how an Optional entry is filled when absent (derived rule), for docs
  std::optional<Range> range;
  std::vector<std::string> choices;
  std::vector<std::pair<std::string, std::string>> reserved;  // known-but-unsupported choices
  std::string pattern;       // regex a String must match fully
  std::size_t min_items = 0; // MapList / ShapeList
  std::string unit;
  std::string doc;
  std::optional<Condition> when;

  // Fluent declaration helpers: one key per statement in schema.cpp.
  Entry& required() { presence = Presence::Required; return *this; }
  Entry& def(std::string yaml) { presence = Presence::Default; default_yaml = std::move(yaml); return *this; }
  Entry& optional(std::string rule) { presence = Presence::Optional; default_doc = std::move(rule); return *this; }
  Entry& gt(double v) { ensure_range(); range->lo = v; range->has_lo = true; range->lo_open = true; return *this; }
  Entry& ge(double v) { ensure_range(); range->lo = v; range->has_lo = true; range->lo_open = false; return *this; }
  Entry& lt(double v) { ensure_range(); range->hi = v; range->has_hi = true; range->hi_open = true; return *this; }
  Entry& le(double v) { ensure_range(); range->hi = v; range->has_hi = true; range->hi_open = false; return *this; }
  Entry& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
  Entry& reserve(std::string choice, std::string why) { reserved.emplace_back(std::move(choice), std::move(why)); return *this; }
  Entry& matches(std::string re) { pattern = std::move(re); return *this; }
  Entry& at_least(std::size_t n) { min_items = n; return *this; }
  Entry& in(std::string u) { unit = std::move(u); return *this; }
  Entry& only_when(std::string key, std::vector<std::string> values) { when = Condition{std::move(key), std::move(values)}; return *this; }
  Entry& doc_(std::string d) { doc = std::move(d); return *this; }

  std::string child_section() const;  // section its map children are declared in ("" if scalar)

 private:
  void ensure_range() { if (!range) range = Range{}; }
};

// A cross-key rule of one section (e.g. box min < max), checked after its keys validated.
// `input` is the user's map (for marks), `resolved` the map with defaults filled in.
struct Rule {
  std::string section;
  std::string doc;
  std::function<void(const YAML::Node& input, const YAML::Node& resolved, const std::string& path)> check;
};

const std::vector<Entry>& entries();
const std::vector<Rule>& rules();

// Validates the document; returns the resolved tree (defaults filled in, Optional keys absent when
// not given). Throws ConfigError naming `file`.
// inputs_dir: the folder relative input files (surfaces) are read from; empty: the folder of `file`.
YAML::Node validate(const YAML::Node& root, const std::string& file, const std::string& inputs_dir = "");

// Raises a ConfigError at a node of the document currently being validated (used by rules).
[[noreturn]] void fail_at(const YAML::Node& node, const std::string& key, const std::string& message,
                          const std::string& allowed = {});

// A validated surface shape's file (absolute: relative to the folder of the file being read), its placement,
// and the surface itself: read at the first call of a parse, shared by later ones (throws SurfaceError).
std::string surface_file(const YAML::Node& shape);
geometry::Placement surface_placement(const YAML::Node& shape);
std::shared_ptr<const geometry::Surface> surface_of(const YAML::Node& shape);
void forget_surfaces();  // after a parse: the config's shapes hold what they need

std::string format_number(double v);
std::string format_range(const Range& r);

}  // namespace tfsi::config::detail
