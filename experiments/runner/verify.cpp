#include "experiments/runner/verify.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "experiments/runner/hash.hpp"
#include "experiments/runner/perturbed_run.hpp"

namespace hexclimb::runner {

namespace {
std::int64_t int_col(const StoredRun& s, const char* name) {
  auto it = s.columns.find(name);
  if (it == s.columns.end() || !std::holds_alternative<std::int64_t>(it->second))
    throw InputError("run " + s.key + ": column '" + std::string(name) + "' is missing or not an integer");
  return std::get<std::int64_t>(it->second);
}
}  // namespace

std::string scenario_of_sweep(Db& db, const SweepRow& sweep, const std::string& base_dir_override) {
  const SweepSpec spec = parse_sweep_text(sweep.sweep_text, sweep.sweep_path + " (stored in " + db.path() + ")");
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (fs::path(spec.scenario).is_absolute()) candidates.push_back(spec.scenario);
  if (!base_dir_override.empty()) candidates.push_back(fs::path(base_dir_override) / spec.scenario);
  candidates.push_back(fs::path(sweep.base_dir) / spec.scenario);
  candidates.push_back(fs::path(sweep.sweep_path).parent_path() / spec.scenario);
  for (const auto& c : candidates)
    if (fs::exists(c)) return c.lexically_normal().string();
  throw InputError(db.path() + ": sweep '" + sweep.name + "': scenario '" + spec.scenario + "' not found under " +
                   sweep.base_dir + " nor relative to the current directory (pass --base-dir DIR, the directory "
                   "the sweep file was in)");
}

Reconstructed reconstruct(Db& db, const std::string& key, const std::string& base_dir_override) {
  Reconstructed r;
  auto stored = load_run(db, key);
  if (!stored) throw InputError(db.path() + ": no run with key " + key);
  r.stored = std::move(*stored);
  const std::int64_t sweep = int_col(r.stored, "sweep");
  auto sw = sweep_by_id(db, sweep);
  if (!sw) throw InputError(db.path() + ": run " + key + " refers to sweep " + std::to_string(sweep) + ", which is not stored");
  r.sweep = *sw;
  // A margin evaluation (`hexclimb margin`): its parent re-planned from the parent's sweep,
  // with the evaluation's perturbation appended (its overrides = the parent's, then its own).
  if (auto p = r.stored.columns.find("parent");
      p != r.stored.columns.end() && std::holds_alternative<std::string>(p->second)) {
    const Reconstructed parent = reconstruct(db, std::get<std::string>(p->second), base_dir_override);
    const auto stored_ov = nlohmann::json::parse(sql_text(r.stored.columns.at("overrides"))).get<std::vector<std::string>>();
    const auto& base = parent.run.overrides;
    if (stored_ov.size() < base.size() || !std::equal(base.begin(), base.end(), stored_ov.begin()))
      throw InputError(db.path() + ": run " + key + ": its overrides do not begin with those of its parent " +
                       parent.run.key);
    r.run = with_extra_overrides(parent.run, {stored_ov.begin() + std::ptrdiff_t(base.size()), stored_ov.end()});
    r.run.run_index = std::uint64_t(int_col(r.stored, "run_index"));
    r.run.seed = std::uint64_t(int_col(r.stored, "seed"));
    r.run.key = key;
    r.run.parent = parent.run.key;
    r.scenario_path = parent.scenario_path;
    return r;
  }
  const SweepSpec spec = parse_sweep_text(r.sweep.sweep_text, r.sweep.sweep_path + " (stored in " + db.path() + ")");
  if (spec.sampler == SamplerKind::Adaptive) {
    // The design of an adaptive sweep depends on earlier outcomes: the run is read back from its row
    // (point, replicate, round and the varied values in its p_* columns).
    r.run.run_index = std::uint64_t(int_col(r.stored, "run_index"));
    r.run.point = std::uint64_t(int_col(r.stored, "point"));
    r.run.replicate = std::uint64_t(int_col(r.stored, "replicate"));
    r.run.seed = derive_run_seed(spec.seed, r.run.point, r.run.replicate);
    r.run.adaptive_round = int_col(r.stored, "adaptive_round");
    r.run.overrides = spec.fixed_overrides;
    for (const auto& k : spec.varied_keys()) {
      auto it = r.stored.columns.find(param_column(k));
      if (it == r.stored.columns.end() || !std::holds_alternative<double>(it->second))
        throw InputError("run " + key + ": column '" + param_column(k) + "' is missing or not a real");
      const double v = std::get<double>(it->second);
      r.run.varied.emplace_back(k, v);
      r.run.overrides.push_back(k + "=" + to_text(ParamValue(v)));
    }
  } else {
    r.run = plan_run(spec, unit_samples_of(spec), std::uint64_t(int_col(r.stored, "run_index")));
  }
  r.run.key = key;
  r.scenario_path = scenario_of_sweep(db, r.sweep, base_dir_override);
  // A sweep with design = true: the run applied its geometry's stored design first.
  if (spec.design) {
    const std::string digest = design_digest(r.scenario_path, r.run.overrides);
    auto col = r.stored.columns.find("design");
    if (col != r.stored.columns.end() && std::holds_alternative<std::string>(col->second) &&
        std::get<std::string>(col->second) != digest)
      throw InputError(db.path() + ": run " + key + " names design " + std::get<std::string>(col->second) +
                       " but its geometry's design digest is now " + digest +
                       " (the scenario or the design code changed since the sweep)");
    const std::optional<StoredDesign> d = load_design(db, digest);
    if (!d)
      throw InputError(db.path() + ": run " + key + ": the design " + digest +
                       " of its geometry is missing from table designs (a run of a sweep with design = true is "
                       "re-simulated with its stored design)");
    std::vector<std::string> ov = d->design.overlay();
    ov.insert(ov.end(), r.run.overrides.begin(), r.run.overrides.end());
    r.run.overrides = std::move(ov);
  }
  return r;
}

std::vector<Mismatch> compare(const StoredRun& stored, const RunRecord& rec) {
  std::vector<Mismatch> out;
  std::map<std::string, SqlValue> fresh;
  for (const auto& c : rec.columns) fresh[c.name] = c.value;
  std::set<std::string> names;
  // A database of an older schema version has another layout (version 2: per-stage values
  // as columns, which this build stores as stage_metrics rows): the columns both layouts
  // have are compared, the rest through the digest of result_json.
  const bool same_layout = stored.schema >= kSchemaVersion;
  for (const auto& [k, v] : stored.columns)
    if (same_layout || fresh.count(k)) names.insert(k);
  for (const auto& [k, v] : fresh)
    if (same_layout || stored.columns.count(k)) names.insert(k);
  for (const auto& v : rec.schema_violations) out.push_back({stored.key, "schema", "", v});
  for (const auto& name : names) {
    if (name == "key" || name == "sweep" || is_execution_column(name)) continue;
    auto s = stored.columns.find(name);
    auto f = fresh.find(name);
    const SqlValue sv = s == stored.columns.end() ? SqlValue{} : s->second;
    const SqlValue fv = f == fresh.end() ? SqlValue{} : f->second;
    if (s == stored.columns.end()) {
      out.push_back({stored.key, name, "<no such column>", sql_text(fv)});
      continue;
    }
    if (!same_value(sv, fv)) out.push_back({stored.key, name, sql_text(sv), sql_text(fv)});
  }
  // The stored digest must also match the stored result text (catches an edited result_json).
  auto rj = stored.columns.find("result_json");
  auto dg = stored.columns.find("digest");
  if (rj != stored.columns.end() && dg != stored.columns.end() && std::holds_alternative<std::string>(rj->second) &&
      std::holds_alternative<std::string>(dg->second) &&
      sha1_hex(std::get<std::string>(rj->second)) != std::get<std::string>(dg->second))
    out.push_back({stored.key, "digest (of stored result_json)", std::get<std::string>(dg->second),
                   sha1_hex(std::get<std::string>(rj->second))});

  if (stored.torque_peaks.size() != rec.torque_peaks.size())
    out.push_back({stored.key, "torque_peaks rows", std::to_string(stored.torque_peaks.size()),
                   std::to_string(rec.torque_peaks.size())});
  else
    for (std::size_t i = 0; i < rec.torque_peaks.size(); ++i) {
      const auto &a = stored.torque_peaks[i], &b = rec.torque_peaks[i];
      const std::string j = "torque_peaks[joint " + std::to_string(b.joint) + "].";
      if (a.joint != b.joint) out.push_back({stored.key, j + "joint", std::to_string(a.joint), std::to_string(b.joint)});
      if (!same_value(a.peak_nm, b.peak_nm)) out.push_back({stored.key, j + "peak_nm", sql_text(a.peak_nm), sql_text(b.peak_nm)});
      if (!same_value(a.peak_norm, b.peak_norm))
        out.push_back({stored.key, j + "peak_norm", sql_text(a.peak_norm), sql_text(b.peak_norm)});
      if (!same_value(a.saturation_s, b.saturation_s))
        out.push_back({stored.key, j + "saturation_s", sql_text(a.saturation_s), sql_text(b.saturation_s)});
    }
  if (stored.events.size() != rec.events.size())
    out.push_back({stored.key, "events rows", std::to_string(stored.events.size()), std::to_string(rec.events.size())});
  else
    for (std::size_t i = 0; i < rec.events.size(); ++i) {
      const auto &a = stored.events[i], &b = rec.events[i];
      const std::pair<const char*, std::pair<const SqlValue*, const SqlValue*>> fields[] = {
          {"t", {&a.t, &b.t}},         {"kind", {&a.kind, &b.kind}}, {"stage", {&a.stage, &b.stage}},
          {"leg", {&a.leg, &b.leg}},   {"link", {&a.link, &b.link}}, {"detail", {&a.detail, &b.detail}}};
      for (const auto& [name, v] : fields)
        if (!same_value(*v.first, *v.second))
          out.push_back({stored.key, "events[" + std::to_string(i) + "]." + name, sql_text(*v.first), sql_text(*v.second)});
    }
  if (stored.schema >= 3) {  // the per-stage tables exist since version 3
    if (stored.stage_metrics.size() != rec.stage_metrics.size())
      out.push_back({stored.key, "stage_metrics rows", std::to_string(stored.stage_metrics.size()),
                     std::to_string(rec.stage_metrics.size())});
    else
      for (std::size_t i = 0; i < rec.stage_metrics.size(); ++i) {
        const auto &a = stored.stage_metrics[i], &b = rec.stage_metrics[i];
        auto id = [](const StageMetricRow& m) { return std::to_string(m.stage_index) + " " + m.stage + " " + m.metric; };
        const std::string at = "stage_metrics[" + id(b) + "]";
        if (a.stage_index != b.stage_index || a.stage != b.stage || a.metric != b.metric)
          out.push_back({stored.key, "stage_metrics row " + std::to_string(i), id(a), id(b)});
        else if (!same_value(a.value, b.value))
          out.push_back({stored.key, at, sql_text(a.value), sql_text(b.value)});
      }
    if (stored.stage_statics.size() != rec.stage_statics.size())
      out.push_back({stored.key, "stage_statics rows", std::to_string(stored.stage_statics.size()),
                     std::to_string(rec.stage_statics.size())});
    else
      for (std::size_t i = 0; i < rec.stage_statics.size(); ++i) {
        const auto &a = stored.stage_statics[i], &b = rec.stage_statics[i];
        const std::string at = "stage_statics[" + std::to_string(b.stage_index) + " " + b.stage + "]";
        if (a.stage_index != b.stage_index || a.stage != b.stage)
          out.push_back({stored.key, "stage_statics row " + std::to_string(i), a.stage, b.stage});
        for (const auto& [name, v] : {std::pair<const char*, std::pair<const SqlValue*, const SqlValue*>>{
                                          "min_friction", {&a.min_friction, &b.min_friction}},
                                      {"time_s", {&a.time_s, &b.time_s}},
                                      {"binding", {&a.binding, &b.binding}}})
          if (!same_value(*v.first, *v.second))
            out.push_back({stored.key, at + "." + name, sql_text(*v.first), sql_text(*v.second)});
      }
  }
  return out;
}

VerifyOutcome verify_runs(Db& db, const Engine& engine, const CodeVersion& code, const std::vector<std::string>& keys,
                          int threads, const std::string& base_dir_override) {
  VerifyOutcome out;
  std::vector<Reconstructed> todo;
  std::set<std::string> other_versions;
  for (const auto& k : keys) {
    todo.push_back(reconstruct(db, k, base_dir_override));
    if (todo.back().sweep.code_version != code.id()) other_versions.insert(todo.back().sweep.code_version);
  }
  for (const auto& v : other_versions)
    out.notes.push_back("runs written by code version " + v + " are re-simulated with " + code.id() +
                        " (run keys not compared)");
  if (const int v = schema_version(db); v < kSchemaVersion)
    out.notes.push_back("database of schema version " + std::to_string(v) + ": the columns it shares with version " +
                        std::to_string(kSchemaVersion) + " are compared, its other values through the digest of result_json");
  std::vector<std::vector<Mismatch>> found(todo.size());
  const long n = long(todo.size());
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(dynamic, 1)
  for (long i = 0; i < n; ++i) {
    const Reconstructed& r = todo[std::size_t(i)];
    const auto scenario = r.stored.columns.count("scenario") ? sql_text(r.stored.columns.at("scenario")) : "";
    RunRecord rec = execute_run(engine, r.scenario_path, scenario, r.run, 0);
    auto& m = found[std::size_t(i)];
    m = compare(r.stored, rec);
    if (r.sweep.code_version == code.id()) {
      try {
        std::ifstream in(r.scenario_path, std::ios::binary);
        std::ostringstream os;
        os << in.rdbuf();
        const std::string key = run_key(code.id(), sha1_hex(os.str()), engine.resolve(r.scenario_path, r.run.overrides), r.run.seed);
        if (key != r.stored.key) m.push_back({r.stored.key, "key (scenario or parameters changed)", r.stored.key, key});
      } catch (const std::exception& e) {
        m.push_back({r.stored.key, "key", r.stored.key, std::string("cannot recompute: ") + e.what()});
      }
    }
  }
  for (auto& f : found) out.mismatches.insert(out.mismatches.end(), f.begin(), f.end());
  out.checked = todo.size();
  return out;
}

std::vector<Redesigned> redesign_stored(Db& db, const std::string& base_dir_override, int threads,
                                        std::ostream& progress) {
  std::vector<Redesigned> out;
  const std::vector<StoredDesign> stored = load_designs(db);
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const StoredDesign& s = stored[i];
    Redesigned r;
    r.digest = s.design.digest;
    r.stored = s.design.canonical();
    std::optional<SweepRow> sweep = s.sweep ? sweep_by_id(db, *s.sweep) : std::nullopt;
    if (!sweep) {
      r.note = "its sweep (" + (s.sweep ? std::to_string(*s.sweep) : std::string("none")) +
               ") is not stored: the scenario it was designed for is unknown";
      out.push_back(r);
      continue;
    }
    const std::string scenario = scenario_of_sweep(db, *sweep, base_dir_override);
    const std::string digest = design_digest(scenario, s.overrides, s.design.torque_share);
    if (digest != r.digest) {
      r.note = "its inputs now give digest " + digest + " (the scenario or the design code changed)";
      out.push_back(r);
      continue;
    }
    progress << "redesign " << i + 1 << "/" << stored.size() << " " << r.digest << ": budget " << s.design.budget
             << ", seed " << s.design.seed << " (" << s.origin << ")\n" << std::flush;
    DesignOptions o;
    o.budget = s.design.budget;
    o.seed = s.design.seed;
    o.torque_share = s.design.torque_share;
    o.threads = std::max(1, threads);
    const Design d = design_programme(scenario, s.overrides, o);
    r.recomputed = d.canonical();
    r.wall_s = d.wall_s;
    r.evaluations = d.evaluations;
    r.same = r.recomputed == r.stored;
    out.push_back(r);
  }
  return out;
}

std::vector<std::string> sample_keys(const std::vector<std::string>& keys, std::size_t n, std::uint64_t seed) {
  if (n >= keys.size()) return keys;
  std::vector<std::pair<std::uint64_t, std::string>> h;
  for (const auto& k : keys) h.emplace_back(counter_hash(seed, "verify-sample", {std::stoull(sha1_hex(k).substr(0, 16), nullptr, 16)}), k);
  std::sort(h.begin(), h.end());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(h[i].second);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace hexclimb::runner
