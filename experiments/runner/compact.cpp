#include "experiments/runner/compact.hpp"

#include "experiments/runner/columns.hpp"

namespace hexclimb::runner {

namespace {

RunJson hollow(const RunJson& v, RunJson& leaves) {
  if (v.is_object()) {
    RunJson o = RunJson::object();
    for (auto it = v.begin(); it != v.end(); ++it) o[it.key()] = hollow(it.value(), leaves);
    return o;
  }
  if (v.is_array()) {
    RunJson a = RunJson::array();
    for (const auto& e : v) a.push_back(hollow(e, leaves));
    return a;
  }
  leaves.push_back(v);
  return nullptr;
}

RunJson fill(const RunJson& skel, const RunJson& values, std::size_t& at, const std::string& what) {
  if (skel.is_object()) {
    RunJson o = RunJson::object();
    for (auto it = skel.begin(); it != skel.end(); ++it) o[it.key()] = fill(it.value(), values, at, what);
    return o;
  }
  if (skel.is_array()) {
    RunJson a = RunJson::array();
    for (const auto& e : skel) a.push_back(fill(e, values, at, what));
    return a;
  }
  if (at >= values.size())
    throw InputError(what + ": its stage values are fewer than its stage layout has places (" +
                     std::to_string(values.size()) + ")");
  return values[at++];
}

bool is_hole(const RunJson& v, const char* hole) { return v.is_string() && v.get_ref<const std::string&>() == hole; }

std::size_t count_leaves(const RunJson& v) {
  if (v.is_object() || v.is_array()) {
    std::size_t n = 0;
    for (const auto& e : v) n += count_leaves(e);
    return n;
  }
  return 1;
}

}  // namespace

std::size_t skeleton_leaves(const RunJson& skeleton) {
  std::size_t n = 0;
  for (const auto& e : skeleton) n += count_leaves(e);
  return n;
}

ResultParts split_result(const RunJson& phys) {
  ResultParts p;
  p.residual = phys;
  if (!phys.is_object()) return p;
  if (auto it = phys.find("params"); it != phys.end() && it->is_object()) {
    p.params = *it;
    p.residual["params"] = kParamsHole;
  }
  RunJson skel = RunJson::object();
  for (auto it = phys.begin(); it != phys.end(); ++it)
    if (is_per_stage_key(it.key(), it.value())) {
      skel[it.key()] = hollow(it.value(), p.stage_values);
      p.residual[it.key()] = kStageHole;
    }
  if (!skel.empty()) p.stage_skeleton = std::move(skel);
  if (auto s = phys.find("statics"); s != phys.end() && s->is_object())
    if (auto ps = s->find("per_stage"); ps != s->end() && ps->is_array()) {
      p.statics_per_stage = *ps;
      p.residual["statics"]["per_stage"] = kStaticsHole;
    }
  return p;
}

RunJson put_back_stage_values(RunJson r, const RunJson& skeleton, const RunJson& values, const std::string& what) {
  if (!r.is_object()) return r;
  std::size_t at = 0;
  bool holes = false;
  for (auto it = r.begin(); it != r.end(); ++it)
    if (is_hole(it.value(), kStageHole)) {
      holes = true;
      if (!skeleton.contains(it.key()))
        throw InputError(what + ": its result refers to stage values (" + it.key() + ") that are missing");
      it.value() = fill(skeleton.at(it.key()), values, at, what);
    }
  if (holes && at != values.size())
    throw InputError(what + ": its stage values (" + std::to_string(values.size()) +
                     ") do not fit its stage layout (" + std::to_string(at) + " places)");
  return r;
}

RunJson join_result(RunJson r, const RunJson* params, const RunJson* skeleton, const RunJson* values,
                    const RunJson* per_stage, const std::string& what) {
  if (!r.is_object()) return r;
  if (auto it = r.find("params"); it != r.end() && is_hole(*it, kParamsHole)) {
    if (!params) throw InputError(what + ": its result refers to stored parameters (param_bases) that are missing");
    *it = *params;
  }
  if (skeleton && values) {
    r = put_back_stage_values(std::move(r), *skeleton, *values, what);
  } else {
    for (auto it = r.begin(); it != r.end(); ++it)
      if (is_hole(it.value(), kStageHole))
        throw InputError(what + ": its result refers to stage values (" + it.key() + ") that are missing");
  }
  if (auto s = r.find("statics"); s != r.end() && s->is_object())
    if (auto ps = s->find("per_stage"); ps != s->end() && is_hole(*ps, kStaticsHole)) {
      if (!per_stage) throw InputError(what + ": its result refers to programme statics that are missing");
      *ps = *per_stage;
    }
  return r;
}

}  // namespace hexclimb::runner
