#pragma once
// Sweep expansion: from a base spec and its "sweep" to the list of points, each a full spec.
//
//   "sweep": [PATCH, PATCH, ...]                           explicit points, each a merge patch
//   "sweep": {"path": "problem.floor", "values": [0, 4]}   one field by JSON path
//   "sweep": {"paths": ["a", "b"], "values": [[1, 2], [3, 4]]}   fields that vary together
//   "sweep": {"product": [AXIS, AXIS, ...]}                cartesian product, first axis slowest
// where an AXIS is {"path", "values"}, {"paths", "values"} or {"patches": [PATCH, ...]}.
// A PATCH is an object merged into the base (RFC 7386: null removes a key, so it restores the
// default); its "label" names the point.
#include "experiments/json_reader.hpp"

#include <string>
#include <vector>

namespace hexshape::experiments {

struct SweepPoint {
  Json spec;              // the base with this point's values (no "sweep")
  Json parameters;        // {"path": value, ...} or {"patch": {...}} for what this point set
  std::string label;      // "problem.floor=0, mesh.cells=[10,10,10]" or the patch's label
};

// `base` without its "sweep"; `sweep` null gives the single point `base`.
std::vector<SweepPoint> expand_sweep(const Json& base, const Json* sweep);

}  // namespace hexshape::experiments
