#include "experiments/runner/sweep_spec.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

namespace hexclimb::runner {

std::string to_string(AxisScale s) { return s == AxisScale::Log ? "log" : "linear"; }
std::string to_string(SamplerKind k) {
  switch (k) {
    case SamplerKind::None: return "none";
    case SamplerKind::Random: return "random";
    case SamplerKind::Lhs: return "lhs";
    case SamplerKind::Sobol: return "sobol";
    case SamplerKind::Adaptive: return "adaptive";
  }
  return "?";
}

std::uint64_t SweepSpec::grid_point_count() const {
  std::uint64_t n = 1;
  for (const auto& a : grid) n *= a.values.size();
  return n;
}
std::uint64_t SweepSpec::samples_per_grid_point() const {
  return sampler == SamplerKind::None || sampler == SamplerKind::Adaptive ? 1 : std::uint64_t(sample_count);
}
std::vector<std::string> SweepSpec::varied_keys() const {
  std::vector<std::string> k;
  for (const auto& a : grid) k.push_back(a.key);
  for (const auto& r : ranges) k.push_back(r.key);
  return k;
}

double grid_decimal(double x, double magnitude) {
  if (!std::isfinite(x)) return x;
  const double tolerance = kGridDecimalTolerance * std::max(magnitude, std::fabs(x));
  if (std::fabs(x) <= tolerance) return 0.0;  // a crossing of zero: 1.4e-17 is 0
  for (int p = 1; p <= kGridDecimalDigits; ++p) {
    char buf[64];
    const auto w = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, p);
    double d = 0;
    std::from_chars(buf, w.ptr, d);
    if (std::fabs(d - x) <= tolerance) return d;
  }
  return x;
}

namespace {

struct Ctx {
  const std::string& source;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(source + ": key '" + key + "': " + what);
  }
};

std::string node_kind(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

// Children of a table in file order (toml++ tables are sorted by key).
std::vector<std::pair<std::string, const toml::node*>> in_file_order(const toml::table& t) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  for (const auto& [k, v] : t) out.emplace_back(std::string(k.str()), &v);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const auto &sa = a.second->source().begin, &sb = b.second->source().begin;
    return sa.line != sb.line ? sa.line < sb.line : sa.column < sb.column;
  });
  return out;
}

double number(const Ctx& c, const std::string& key, const toml::node* n) {
  if (!n) c.fail(key, "missing (expected a number)");
  if (auto d = n->as_floating_point()) return d->get();
  if (auto i = n->as_integer()) return double(i->get());
  c.fail(key, "expected a number, got " + node_kind(*n));
}

std::int64_t integer(const Ctx& c, const std::string& key, const toml::node* n, std::int64_t lo) {
  if (!n) c.fail(key, "missing (expected an integer >= " + std::to_string(lo) + ")");
  auto i = n->as_integer();
  if (!i) c.fail(key, "expected an integer >= " + std::to_string(lo) + ", got " + node_kind(*n));
  if (i->get() < lo) c.fail(key, "expected an integer >= " + std::to_string(lo) + ", got " + std::to_string(i->get()));
  return i->get();
}

AxisScale scale_of(const Ctx& c, const std::string& key, const toml::node* n) {
  if (!n) return AxisScale::Linear;
  auto s = n->as_string();
  if (!s) c.fail(key, "expected \"linear\" or \"log\", got " + node_kind(*n));
  if (s->get() == "linear") return AxisScale::Linear;
  if (s->get() == "log") return AxisScale::Log;
  c.fail(key, "expected \"linear\" or \"log\", got \"" + s->get() + "\"");
}

ParamValue scalar_value(const Ctx& c, const std::string& key, const toml::node& n) {
  if (auto d = n.as_floating_point()) {
    if (!std::isfinite(d->get())) c.fail(key, "expected a finite number");
    return d->get();
  }
  if (auto i = n.as_integer()) return i->get();
  if (auto b = n.as_boolean()) return b->get();
  if (auto s = n.as_string()) return s->get();
  if (auto a = n.as_array(); a && a->size() == 3) {
    Vec3Value v{};
    for (std::size_t k = 0; k < 3; ++k) v[k] = number(c, key, a->get(k));
    return v;
  }
  c.fail(key, "expected a number, boolean, string or [x, y, z], got " + node_kind(n));
}

void check_keys(const Ctx& c, const std::string& where, const toml::table& t, const std::set<std::string>& allowed) {
  for (const auto& [k, v] : t) {
    std::string key(k.str());
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      c.fail(where.empty() ? key : where + "." + key, "unknown key (expected one of: " + list + ")");
    }
  }
}

// A table is an axis/range specification (rather than one level of an unquoted dotted
// key) when its anchor key ("start", "values", "lo", "hi") holds a value, not a table.
// Unknown keys next to the anchor are then reported by check_keys().
bool looks_like(const toml::table& t, const std::set<std::string>&, const char* anchor) {
  const toml::node* a = t.get(anchor);
  return a && !a->is_table();
}

GridAxis expand_axis(const Ctx& c, const std::string& key, const std::string& where, const toml::table& t) {
  check_keys(c, where, t, {"start", "stop", "count", "scale", "values"});
  GridAxis ax{key, {}};
  if (auto v = t.get("values")) {
    if (t.contains("start") || t.contains("stop") || t.contains("count"))
      c.fail(where, "give either values = [...] or start/stop/count, not both");
    auto a = v->as_array();
    if (!a) c.fail(where + ".values", "expected an array of values, got " + node_kind(*v));
    if (a->empty()) c.fail(where + ".values", "empty list (expected at least one value)");
    for (const auto& e : *a) ax.values.push_back(scalar_value(c, where + ".values", e));
    // `scale` next to an explicit list says how to draw the axis (the values are used as given).
    ax.scale = scale_of(c, where + ".scale", t.get("scale"));
    if (ax.scale == AxisScale::Log)
      for (const auto& v : ax.values) {
        const double* d = std::get_if<double>(&v);
        const std::int64_t* i = std::get_if<std::int64_t>(&v);
        if (!(d && *d > 0) && !(i && *i > 0)) c.fail(where + ".scale", "log scale expects every value to be a number > 0");
      }
    return ax;
  }
  const double start = number(c, where + ".start", t.get("start"));
  const double stop = number(c, where + ".stop", t.get("stop"));
  const std::int64_t count = integer(c, where + ".count", t.get("count"), 1);
  const AxisScale scale = scale_of(c, where + ".scale", t.get("scale"));
  if (!std::isfinite(start) || !std::isfinite(stop)) c.fail(where, "start and stop must be finite");
  if (count > 1 && start == stop) c.fail(where, "empty range: start == stop with count > 1 (expected start != stop)");
  if (scale == AxisScale::Log && (start <= 0 || stop <= 0))
    c.fail(where + ".scale", "log scale expects start > 0 and stop > 0");
  ax.scale = scale;
  ax.expanded = true;
  std::vector<ParamValue>& out = ax.values;
  // Linear: start + i (stop - start) / (count - 1), snapped at the axis' magnitude; log: the
  // same in log(x), snapped relative to the point itself (see grid_decimal()).
  const double magnitude = std::max(std::fabs(start), std::fabs(stop));
  for (std::int64_t i = 0; i < count; ++i) {
    if (count == 1) { out.push_back(start); break; }
    double x = scale == AxisScale::Linear
                   ? grid_decimal(start + (stop - start) * double(i) / double(count - 1), magnitude)
                   : grid_decimal(std::exp(std::log(start) + (std::log(stop) - std::log(start)) * double(i) / double(count - 1)),
                                  0);
    if (i == 0) x = start;
    if (i == count - 1) x = stop;
    out.push_back(x);
  }
  return ax;
}

void parse_grid(const Ctx& c, const toml::table& t, const std::string& prefix, SweepSpec& s) {
  for (const auto& [k, node] : in_file_order(t)) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    const std::string where = "grid." + key;
    if (auto a = node->as_array()) {
      if (a->empty()) c.fail(where, "empty list (expected at least one value)");
      GridAxis ax{key, {}};
      for (const auto& e : *a) ax.values.push_back(scalar_value(c, where, e));
      s.grid.push_back(std::move(ax));
    } else if (auto sub = node->as_table()) {
      if (looks_like(*sub, {"start", "stop", "count", "scale", "values"}, "start") ||
          looks_like(*sub, {"start", "stop", "count", "scale", "values"}, "values"))
        s.grid.push_back(expand_axis(c, key, where, *sub));
      else
        parse_grid(c, *sub, key, s);  // unquoted dotted key: contact.friction = [...]
    } else {
      c.fail(where, "expected a list of values or { start, stop, count[, scale] }, got " + node_kind(*node));
    }
  }
}

void parse_ranges(const Ctx& c, const toml::table& t, const std::string& prefix, SweepSpec& s,
                  const std::string& table = "sample.ranges") {
  const bool adaptive = table == "adaptive.ranges";
  const std::set<std::string> spec = adaptive ? std::set<std::string>{"lo", "hi", "scale", "bins", "slices"}
                                              : std::set<std::string>{"lo", "hi", "scale", "bins"};
  for (const auto& [k, node] : in_file_order(t)) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    const std::string where = table + "." + key;
    auto sub = node->as_table();
    if (!sub) {
      if (adaptive && (node->is_array() || node->is_string()))
        c.fail(where, "a categorical or listed axis is not supported by the adaptive sampler yet (expected a "
                      "continuous range { lo, hi[, scale][, slices] })");
      c.fail(where, std::string("expected { lo, hi[, scale][, bins]") + (adaptive ? "[, slices]" : "") + " }, got " +
                        node_kind(*node));
    }
    if (!looks_like(*sub, spec, "lo") && !looks_like(*sub, spec, "hi")) {
      parse_ranges(c, *sub, key, s, table);
      continue;
    }
    check_keys(c, where, *sub, spec);
    SampledRange r;
    r.key = key;
    r.lo = number(c, where + ".lo", sub->get("lo"));
    r.hi = number(c, where + ".hi", sub->get("hi"));
    r.scale = scale_of(c, where + ".scale", sub->get("scale"));
    if (auto b = sub->get("bins")) r.bins = int(integer(c, where + ".bins", b, 1));
    if (auto n = sub->get("slices")) r.slices = int(integer(c, where + ".slices", n, 1));
    if (!std::isfinite(r.lo) || !std::isfinite(r.hi) || !(r.lo < r.hi))
      c.fail(where, "empty range: expected finite lo < hi, got lo = " + format_double(r.lo) + ", hi = " + format_double(r.hi));
    if (r.scale == AxisScale::Log && r.lo <= 0) c.fail(where + ".scale", "log scale expects lo > 0");
    s.ranges.push_back(r);
  }
}

void flatten_set(const Ctx& c, const toml::table& t, const std::string& prefix, SweepSpec& s) {
  for (const auto& [k, node] : in_file_order(t)) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (auto sub = node->as_table()) {
      flatten_set(c, *sub, key, s);
      continue;
    }
    s.fixed_overrides.push_back(key + "=" + to_text(scalar_value(c, "set." + key, *node)));
  }
}

std::string override_key(const std::string& o) { return o.substr(0, o.find('=')); }

// sampler = "adaptive": the [adaptive] table and its ranges (see sweep_spec.hpp).
void parse_adaptive(const Ctx& c, const toml::table& root, SweepSpec& s) {
  if (auto g = root.get("grid")) {
    // The first axis named: a categorical one (strings) is named as such.
    std::string key = "grid", what = "an adaptive sweep varies continuous ranges only ([adaptive.ranges]), not [grid] axes";
    SweepSpec tmp;
    if (auto t = g->as_table()) {
      parse_grid(c, *t, "", tmp);
      if (!tmp.grid.empty()) {
        key = "grid." + tmp.grid[0].key;
        for (const auto& ax : tmp.grid)
          for (const auto& v : ax.values)
            if (std::holds_alternative<std::string>(v) || std::holds_alternative<bool>(v)) {
              key = "grid." + ax.key;
              what = "a categorical axis is not supported by the adaptive sampler yet (expected continuous ranges "
                     "in [adaptive.ranges]; run one adaptive sweep per value, the value in [set])";
              c.fail(key, what);
            }
      }
    }
    c.fail(key, what + " (move the axis to [adaptive.ranges] as { lo, hi })");
  }
  if (root.get("sample")) c.fail("sample", "an adaptive sweep has no [sample] table (its design is in [adaptive])");
  const toml::node* n = root.get("adaptive");
  if (!n || !n->as_table()) c.fail("adaptive", "missing (expected a table: sampler = \"adaptive\" needs [adaptive])");
  const toml::table& t = *n->as_table();
  check_keys(c, "adaptive", t,
             {"initial", "initial_count", "budget", "batch", "boundary_axis", "resolution", "wilson_half_width", "ranges"});
  s.sampler = SamplerKind::Adaptive;
  AdaptiveSpec& a = s.adaptive;
  if (auto i = t.get("initial")) {
    auto v = i->as_string();
    if (!v) c.fail("adaptive.initial", "expected one of \"sobol\", \"lhs\", \"grid\", got " + node_kind(*i));
    a.initial = v->get();
    if (a.initial != "sobol" && a.initial != "lhs" && a.initial != "grid")
      c.fail("adaptive.initial", "unknown initial design \"" + a.initial + "\" (expected one of \"sobol\", \"lhs\", \"grid\")");
  }
  a.initial_count = integer(c, "adaptive.initial_count", t.get("initial_count"), 1);
  a.budget = integer(c, "adaptive.budget", t.get("budget"), 1);
  a.batch = integer(c, "adaptive.batch", t.get("batch"), 1);
  const std::int64_t initial_runs = a.initial_count * s.replicates;
  if (a.budget < initial_runs)
    c.fail("adaptive.budget", "expected at least the initial design's " + std::to_string(initial_runs) +
                                  " runs (initial_count " + std::to_string(a.initial_count) + " x replicates " +
                                  std::to_string(s.replicates) + "), got " + std::to_string(a.budget));
  auto positive = [&](const char* key, double& out) {
    const toml::node* v = t.get(key);
    if (!v) return;
    out = number(c, std::string("adaptive.") + key, v);
    if (!(out > 0) || !std::isfinite(out))
      c.fail(std::string("adaptive.") + key, "expected a positive number, got " + format_double(out));
  };
  positive("resolution", a.resolution);
  positive("wilson_half_width", a.wilson_half_width);
  if (a.wilson_half_width >= 0.5) c.fail("adaptive.wilson_half_width", "expected a number in (0, 0.5), got " + format_double(a.wilson_half_width));
  if (a.resolution == 0 && a.wilson_half_width == 0)
    c.fail("adaptive.resolution", "missing: give a target, resolution = (half-width of the boundary's 95 % band, in "
                                  "the boundary axis' unit) and/or wilson_half_width = (at boundary points)");
  const toml::node* r = t.get("ranges");
  if (!r || !r->as_table()) c.fail("adaptive.ranges", "missing (expected a table of { lo, hi[, scale][, slices] } ranges)");
  parse_ranges(c, *r->as_table(), "", s, "adaptive.ranges");
  if (s.ranges.empty() || s.ranges.size() > 3)
    c.fail("adaptive.ranges", "expected one to three continuous axes, got " + std::to_string(s.ranges.size()));
  const toml::node* b = t.get("boundary_axis");
  if (!b || !b->as_string())
    c.fail("adaptive.boundary_axis", "missing (expected the key of one of [adaptive.ranges], along which the 50 % "
                                     "point is located)");
  a.boundary_axis = b->as_string()->get();
  bool found = false;
  std::string keys;
  for (auto& rg : s.ranges) {
    keys += (keys.empty() ? "" : ", ") + rg.key;
    if (rg.key == a.boundary_axis) {
      found = true;
      if (rg.slices != 0)
        c.fail("adaptive.ranges." + rg.key + ".slices", "the boundary axis is continuous: slices apply to the other axes");
    } else if (rg.slices == 0) {
      rg.slices = 5;
    }
    if (rg.slices > 0) rg.bins = rg.slices;
  }
  if (!found)
    c.fail("adaptive.boundary_axis", "expected one of the [adaptive.ranges] keys (" + keys + "), got \"" + a.boundary_axis + "\"");
  if (a.initial == "grid") {
    std::int64_t slices = 1;
    for (const auto& rg : s.ranges) slices *= std::max(1, rg.slices);
    if (a.initial_count % slices != 0)
      c.fail("adaptive.initial_count", "a grid initial design puts the same number of points on each of the " +
                                           std::to_string(slices) + " slices: expected a multiple of " +
                                           std::to_string(slices) + ", got " + std::to_string(a.initial_count));
  }
}

}  // namespace

SweepSpec parse_sweep_text(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column << ": malformed TOML: " << e.description();
    throw InputError(os.str());
  }
  Ctx c{source};
  check_keys(c, "", root,
             {"name", "description", "scenario", "seed", "replicates", "set", "grid", "sample", "sampler", "adaptive", "design",
              "design_budget", "design_seed"});
  SweepSpec s;
  s.source = source;
  s.text = text;

  auto str = [&](const char* key, bool required) -> std::string {
    const toml::node* n = root.get(key);
    if (!n) {
      if (required) c.fail(key, "missing (expected a string)");
      return "";
    }
    auto v = n->as_string();
    if (!v) c.fail(key, "expected a string, got " + node_kind(*n));
    return v->get();
  };
  s.name = str("name", true);
  if (s.name.empty()) c.fail("name", "expected a non-empty string");
  s.description = str("description", false);
  s.scenario = str("scenario", true);
  if (s.scenario.empty()) c.fail("scenario", "expected the path of a scenario TOML file");
  s.seed = std::uint64_t(integer(c, "seed", root.get("seed"), 0));
  if (auto r = root.get("replicates")) s.replicates = integer(c, "replicates", r, 1);

  if (auto n = root.get("design")) {
    auto b = n->as_boolean();
    if (!b) c.fail("design", "expected true or false, got " + node_kind(*n));
    s.design = b->get();
  }
  if (auto n = root.get("design_budget")) {
    if (!s.design) c.fail("design_budget", "applies only with design = true");
    s.design_budget = integer(c, "design_budget", n, 1);
  }
  if (auto n = root.get("design_seed")) {
    if (!s.design) c.fail("design_seed", "applies only with design = true");
    s.design_seed = std::uint64_t(integer(c, "design_seed", n, 0));
  }

  if (auto n = root.get("set")) {
    auto t = n->as_table();
    if (!t) c.fail("set", "expected a table of key = value overrides, got " + node_kind(*n));
    flatten_set(c, *t, "", s);
  }
  if (auto n = root.get("grid")) {
    auto t = n->as_table();
    if (!t) c.fail("grid", "expected a table of axes, got " + node_kind(*n));
    parse_grid(c, *t, "", s);
  }
  if (auto n = root.get("sample")) {
    auto t = n->as_table();
    if (!t) c.fail("sample", "expected a table { method, count, ranges }, got " + node_kind(*n));
    check_keys(c, "sample", *t, {"method", "count", "ranges"});
    const toml::node* m = t->get("method");
    if (!m) c.fail("sample.method", "missing (expected one of \"random\", \"lhs\", \"sobol\")");
    auto ms = m->as_string();
    if (!ms) c.fail("sample.method", "expected one of \"random\", \"lhs\", \"sobol\", got " + node_kind(*m));
    if (ms->get() == "random") s.sampler = SamplerKind::Random;
    else if (ms->get() == "lhs") s.sampler = SamplerKind::Lhs;
    else if (ms->get() == "sobol") s.sampler = SamplerKind::Sobol;
    else c.fail("sample.method", "unknown sampler \"" + ms->get() + "\" (expected one of \"random\", \"lhs\", \"sobol\")");
    s.sample_count = integer(c, "sample.count", t->get("count"), 1);
    const toml::node* r = t->get("ranges");
    if (!r || !r->as_table()) c.fail("sample.ranges", "missing (expected a table of { lo, hi } ranges)");
    parse_ranges(c, *r->as_table(), "", s);
    if (s.ranges.empty()) c.fail("sample.ranges", "empty (expected at least one range)");
  }

  if (auto n = root.get("sampler")) {
    auto v = n->as_string();
    if (!v || v->get() != "adaptive")
      c.fail("sampler", std::string("expected \"adaptive\" (the other samplers are [sample] method = \"random\" | "
                                    "\"lhs\" | \"sobol\"), got ") +
                            (v ? "\"" + v->get() + "\"" : node_kind(*n)));
    parse_adaptive(c, root, s);
    if (s.design)
      c.fail("design", "design = true is not supported with sampler = \"adaptive\" (expected a [grid] or [sample] "
                       "sweep: design the geometries first with a grid sweep, or drop design = true)");
  } else if (root.get("adaptive")) {
    c.fail("adaptive", "an [adaptive] table needs sampler = \"adaptive\" at the top of the file");
  }

  // A key may be set or varied once only.
  std::set<std::string> seen;
  for (const auto& o : s.fixed_overrides) seen.insert(override_key(o));
  for (const auto& k : s.varied_keys()) {
    if (!seen.insert(k).second) c.fail(k, "given more than once (in [set], [grid] or [sample.ranges])");
  }
  return s;
}

SweepSpec load_sweep_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the sweep file");
  std::ostringstream os;
  os << in.rdbuf();
  return parse_sweep_text(os.str(), path);
}

}  // namespace hexclimb::runner
