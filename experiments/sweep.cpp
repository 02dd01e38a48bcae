#include "experiments/sweep.hpp"

namespace hexshape::experiments {
namespace {

constexpr std::size_t kMaxPoints = 100000;

// One axis of a sweep: a list of alternatives, each a list of (path, value) settings or a patch.
struct Alternative {
  std::vector<std::pair<std::string, Json>> settings;
  std::optional<Json> patch;
};
using Axis = std::vector<Alternative>;

std::string compact(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

Axis read_patches(const Json& list, const std::string& where) {
  if (!list.is_array() || list.empty()) throw InputError(where + ": expected a non-empty array of objects");
  Axis axis;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_object())
      throw InputError(index_path(where, static_cast<int>(i)) + ": expected an object (a patch of the spec)");
    if (list[i].contains("sweep") || list[i].contains("repetitions"))
      throw InputError(index_path(where, static_cast<int>(i)) + ": a sweep point cannot set 'sweep' or 'repetitions'");
    Alternative a;
    a.patch = list[i];
    axis.push_back(std::move(a));
  }
  return axis;
}

Axis read_axis(const Json& axis_json, const std::string& where) {
  if (axis_json.is_array()) return read_patches(axis_json, where);
  if (!axis_json.is_object()) throw InputError(where + ": expected an object with 'path' and 'values'");
  for (const auto& [key, value] : axis_json.items())
    if (key != "path" && key != "paths" && key != "values" && key != "patches") {
      const std::string hint = suggestion(key, {"path", "paths", "values", "patches"});
      throw InputError(join_path(where, key) + ": unknown key" + (hint.empty() ? "" : " (" + hint + ")") +
                       " (known here: path, paths, values, patches)");
    }
  const int forms = axis_json.contains("path") + axis_json.contains("paths") + axis_json.contains("patches");
  if (forms != 1) throw InputError(where + ": expected exactly one of 'path', 'paths' or 'patches'");
  if (axis_json.contains("patches")) {
    if (axis_json.contains("values")) throw InputError(join_path(where, "values") + ": not used with 'patches'");
    return read_patches(axis_json["patches"], join_path(where, "patches"));
  }
  std::vector<std::string> paths;
  if (axis_json.contains("path")) {
    if (!axis_json["path"].is_string()) throw InputError(join_path(where, "path") + ": expected a string");
    paths.push_back(axis_json["path"].get<std::string>());
  } else {
    const Json& list = axis_json["paths"];
    if (!list.is_array() || list.empty()) throw InputError(join_path(where, "paths") + ": expected a non-empty array of strings");
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!list[i].is_string()) throw InputError(index_path(join_path(where, "paths"), static_cast<int>(i)) + ": expected a string");
      paths.push_back(list[i].get<std::string>());
    }
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const std::string what = axis_json.contains("path") ? join_path(where, "path") : index_path(join_path(where, "paths"), static_cast<int>(i));
    const auto steps = parse_path(paths[i], what);
    if (steps.front().key == "sweep" || steps.front().key == "repetitions")
      throw InputError(what + ": a sweep cannot set 'sweep' or 'repetitions'");
  }
  if (!axis_json.contains("values")) throw InputError(join_path(where, "values") + ": missing (expected a non-empty array)");
  const Json& values = axis_json["values"];
  const std::string vwhere = join_path(where, "values");
  if (!values.is_array() || values.empty()) throw InputError(vwhere + ": expected a non-empty array");
  Axis axis;
  for (std::size_t i = 0; i < values.size(); ++i) {
    Alternative a;
    if (paths.size() == 1) {
      a.settings.emplace_back(paths[0], values[i]);
    } else {
      if (!values[i].is_array() || values[i].size() != paths.size())
        throw InputError(index_path(vwhere, static_cast<int>(i)) + ": expected an array of " + std::to_string(paths.size()) +
                         " values, one per path");
      for (std::size_t k = 0; k < paths.size(); ++k) a.settings.emplace_back(paths[k], values[i][k]);
    }
    axis.push_back(std::move(a));
  }
  return axis;
}

}  // namespace

std::vector<SweepPoint> expand_sweep(const Json& base, const Json* sweep) {
  if (!sweep || sweep->is_null()) return {SweepPoint{base, Json::object(), ""}};
  std::vector<Axis> axes;
  if (sweep->is_object() && sweep->contains("product")) {
    if (sweep->size() != 1) throw InputError("sweep: 'product' takes no other keys beside it");
    const Json& list = (*sweep)["product"];
    if (!list.is_array() || list.empty()) throw InputError("sweep.product: expected a non-empty array of axes");
    for (std::size_t i = 0; i < list.size(); ++i) axes.push_back(read_axis(list[i], index_path("sweep.product", static_cast<int>(i))));
  } else {
    axes.push_back(read_axis(*sweep, "sweep"));
  }
  std::size_t total = 1;
  for (const Axis& a : axes) {
    total *= a.size();
    if (total > kMaxPoints) throw InputError("sweep: more than " + std::to_string(kMaxPoints) + " points");
  }

  std::vector<SweepPoint> points;
  points.reserve(total);
  std::vector<std::size_t> at(axes.size(), 0);
  for (std::size_t n = 0; n < total; ++n) {
    SweepPoint p{base, Json::object(), ""};
    std::string label;
    bool sweep_named = false;  // a patch's "label" or a "label" path names this point
    auto add = [&](const std::string& piece) { label += (label.empty() ? "" : ", ") + piece; };
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const Alternative& alt = axes[k][at[k]];
      if (alt.patch) {
        merge_patch(p.spec, *alt.patch);
        const Json& shown = *alt.patch;
        if (shown.contains("label") && shown["label"].is_string()) {
          add(shown["label"].get<std::string>());
          sweep_named = true;
        } else {
          add(shown.dump());
        }
        std::string key = "patch";
        if (axes.size() > 1) key += index_path("", static_cast<int>(k));
        p.parameters[key] = shown;
      }
      std::optional<std::string> named;
      for (const auto& [path, value] : alt.settings)
        if (path == "label" && value.is_string()) named = value.get<std::string>();
      for (const auto& [path, value] : alt.settings) {
        set_at(p.spec, parse_path(path, "sweep"), value, "sweep: path '" + path + "'");
        p.parameters[path] = value;
        if (!named) add(path + "=" + compact(value));
      }
      if (named) {
        add(*named);
        sweep_named = true;
      }
    }
    // A label in the base names every point the same; keep the varied values beside it.
    if (!sweep_named && p.spec.contains("label") && p.spec["label"].is_string())
      label = p.spec["label"].get<std::string>() + (label.empty() ? "" : " (" + label + ")");
    p.label = label;
    points.push_back(std::move(p));
    for (std::size_t k = axes.size(); k-- > 0;) {
      if (++at[k] < axes[k].size()) break;
      at[k] = 0;
    }
  }
  return points;
}

}  // namespace hexshape::experiments
