#include "core/sim/params.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include <toml++/toml.h>

namespace hexclimb {

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, r.ptr);
  // Keep a visible decimal marker so the text reads back as a real.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string type_name(ParamType t) {
  switch (t) {
    case ParamType::Real: return "real";
    case ParamType::Int: return "integer";
    case ParamType::Bool: return "boolean";
    case ParamType::String: return "string";
    case ParamType::Vec3: return "3-vector [x, y, z]";
  }
  return "?";
}

std::string to_text(const ParamValue& v) {
  struct V {
    std::string operator()(std::monostate) const { return "unset"; }
    std::string operator()(double d) const { return format_double(d); }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
    std::string operator()(const Vec3Value& a) const {
      return "[" + format_double(a[0]) + ", " + format_double(a[1]) + ", " + format_double(a[2]) + "]";
    }
  };
  return std::visit(V{}, v);
}

void ParamSet::declare(ParamDecl d) {
  if (index_.count(d.key)) throw std::logic_error("parameter declared twice: " + d.key);
  index_[d.key] = decls_.size();
  decls_.push_back(std::move(d));
}

const ParamDecl& ParamSet::decl(const std::string& key) const {
  auto it = index_.find(key);
  if (it == index_.end()) throw std::logic_error("parameter not declared: " + key);
  return decls_[it->second];
}

ParamDecl& ParamSet::mut(const std::string& key, const std::string& source) {
  auto it = index_.find(key);
  if (it == index_.end()) {
    // Suggest keys sharing the first component, to help with typos.
    std::string prefix = key.substr(0, key.find('.'));
    std::string near;
    int n = 0;
    for (const auto& d : decls_)
      if (d.key.rfind(prefix + ".", 0) == 0 && n++ < 8) near += (near.empty() ? "" : ", ") + d.key;
    throw InputError(source + ": unknown key '" + key + "'" +
                     (near.empty() ? std::string(" (run `hexclimb params SCENARIO` for the list of keys)")
                                   : " (keys under '" + prefix + "' include: " + near + ")"));
  }
  return decls_[it->second];
}

namespace {
[[noreturn]] void bad_value(const ParamDecl& d, const std::string& source, const std::string& got) {
  std::ostringstream os;
  os << source << ": key '" << d.key << "' expects a " << type_name(d.type);
  if (d.type == ParamType::Real || d.type == ParamType::Int || d.type == ParamType::Vec3)
    os << " in [" << format_double(d.lo) << ", " << format_double(d.hi) << "]" << (d.unit == "-" || d.unit.empty() ? "" : " " + d.unit);
  if (!d.choices.empty()) {
    os << " (one of";
    for (auto& c : d.choices) os << " \"" << c << "\"";
    os << ")";
  }
  os << ", got " << got;
  throw InputError(os.str());
}
}  // namespace

void ParamSet::set(const std::string& key, const ParamValue& v, const std::string& source) {
  ParamDecl& d = mut(key, source);
  d.given = true;
  auto in_range = [&](double x) { return std::isfinite(x) && x >= d.lo && x <= d.hi; };
  switch (d.type) {
    case ParamType::Real: {
      double x;
      if (auto p = std::get_if<double>(&v)) x = *p;
      else if (auto q = std::get_if<std::int64_t>(&v)) x = double(*q);
      else bad_value(d, source, to_text(v));
      if (!in_range(x)) bad_value(d, source, format_double(x));
      d.value = x;
      return;
    }
    case ParamType::Int: {
      auto p = std::get_if<std::int64_t>(&v);
      if (!p) bad_value(d, source, to_text(v));
      if (!in_range(double(*p))) bad_value(d, source, std::to_string(*p));
      d.value = *p;
      return;
    }
    case ParamType::Bool: {
      auto p = std::get_if<bool>(&v);
      if (!p) bad_value(d, source, to_text(v));
      d.value = *p;
      return;
    }
    case ParamType::String: {
      auto p = std::get_if<std::string>(&v);
      if (!p) bad_value(d, source, to_text(v));
      if (!d.choices.empty()) {
        bool ok = false;
        for (auto& c : d.choices) ok |= (c == *p);
        if (!ok) bad_value(d, source, "\"" + *p + "\"");
      }
      d.value = *p;
      return;
    }
    case ParamType::Vec3: {
      auto p = std::get_if<Vec3Value>(&v);
      if (!p) bad_value(d, source, to_text(v));
      for (double x : *p)
        if (!in_range(x)) bad_value(d, source, to_text(v));
      d.value = *p;
      return;
    }
  }
}

namespace {
std::string trim(std::string s) {
  auto b = s.find_first_not_of(" \t");
  auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

ParamValue parse_text_value(const std::string& text, ParamType want) {
  // Parse through TOML so that --set and files accept the same literals.
  toml::table t;
  try {
    t = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    // Bare words are accepted as strings for string-typed keys.
    if (want == ParamType::String) return text;
    return std::string(text);
  }
  const toml::node* n = t.get("v");
  if (auto d = n->as_floating_point()) return d->get();
  if (auto i = n->as_integer()) return i->get();
  if (auto b = n->as_boolean()) return b->get();
  if (auto s = n->as_string()) return s->get();
  if (auto a = n->as_array()) {
    if (a->size() == 3) {
      Vec3Value out{};
      for (std::size_t k = 0; k < 3; ++k) {
        const toml::node* e = a->get(k);
        if (auto d = e->as_floating_point()) out[k] = d->get();
        else if (auto i = e->as_integer()) out[k] = double(i->get());
        else return text;
      }
      return out;
    }
  }
  return text;
}
}  // namespace

void ParamSet::set_from_text(const std::string& assignment, const std::string& source) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos)
    throw InputError(source + ": expected key=value, got '" + assignment + "'");
  std::string key = trim(assignment.substr(0, eq));
  std::string val = trim(assignment.substr(eq + 1));
  const ParamDecl& d = mut(key, source);
  set(key, parse_text_value(val, d.type), source);
}

double ParamSet::real(const std::string& key) const {
  const auto& v = decl(key).value;
  if (auto p = std::get_if<double>(&v)) return *p;
  throw std::logic_error("parameter " + key + " is not a set real");
}
std::int64_t ParamSet::integer(const std::string& key) const { return std::get<std::int64_t>(decl(key).value); }
bool ParamSet::boolean(const std::string& key) const { return std::get<bool>(decl(key).value); }
const std::string& ParamSet::string(const std::string& key) const { return std::get<std::string>(decl(key).value); }
Vec3Value ParamSet::vec3(const std::string& key) const { return std::get<Vec3Value>(decl(key).value); }
bool ParamSet::is_set(const std::string& key) const {
  return !std::holds_alternative<std::monostate>(decl(key).value);
}

namespace {
ParamValue from_node(const toml::node& n, const std::string& source, const std::string& key) {
  if (auto d = n.as_floating_point()) return d->get();
  if (auto i = n.as_integer()) return i->get();
  if (auto b = n.as_boolean()) return b->get();
  if (auto s = n.as_string()) return s->get();
  if (auto a = n.as_array()) {
    if (a->size() == 3) {
      Vec3Value out{};
      for (std::size_t k = 0; k < 3; ++k) {
        const toml::node* e = a->get(k);
        if (auto d = e->as_floating_point()) out[k] = d->get();
        else if (auto i = e->as_integer()) out[k] = double(i->get());
        else throw InputError(source + ": key '" + key + "': array elements must be numbers");
      }
      return out;
    }
    throw InputError(source + ": key '" + key + "': arrays must have 3 numbers [x, y, z]");
  }
  throw InputError(source + ": key '" + key + "': unsupported value type");
}

void flatten(ParamSet& set, const toml::table& t, const std::string& prefix, const std::string& source,
             const std::vector<std::string>& skip) {
  for (const auto& [k, node] : t) {
    std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (prefix.empty()) {
      bool skipped = false;
      for (auto& s : skip) skipped |= (s == key);
      if (skipped) continue;
    }
    if (auto sub = node.as_table()) {
      flatten(set, *sub, key, source, skip);
      continue;
    }
    set.set(key, from_node(node, source, key), source);
  }
}
}  // namespace

void apply_toml_file(ParamSet& set, const std::string& path, const std::vector<std::string>& skip) {
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": malformed TOML: " << e.description();
    throw InputError(os.str());
  }
  flatten(set, t, "", path, skip);
}

}  // namespace hexclimb
