#pragma once
// Parameters: every tunable number of a run, under a dotted key.
//
// A ParamSet is an ordered table of declared keys, each with a type, a default,
// a unit, an allowed range and one line of documentation.  Scenario files
// (TOML) and `--set key=value` overrides write into it; anything not declared
// is an error naming the file and the key.  Typed config structs (RobotParams,
// DriveParams, ...) are filled from it through one field list per struct
// (see `fields()` in those headers), which serves load, print and store.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace hexclimb {

/// Bad input (config file, key, value, database): the message names the
/// source, the key and what was expected.  Never used for simulation outcomes.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Vec3Value = std::array<double, 3>;
/// std::monostate = "unset" (only for keys declared optional, e.g. contact.friction).
using ParamValue = std::variant<std::monostate, double, std::int64_t, bool, std::string, Vec3Value>;

enum class ParamType { Real, Int, Bool, String, Vec3 };

struct ParamDecl {
  std::string key;       ///< dotted key, e.g. "drive.beta.kp"
  ParamType type;
  ParamValue value;      ///< current (resolved) value
  std::string unit;      ///< SI unit, "" for dimensionless, "-" for none
  double lo = -1e300;    ///< inclusive range for Real/Int (and each Vec3 component)
  double hi = 1e300;
  std::string doc;
  bool optional = false; ///< may stay unset (monostate)
  std::vector<std::string> choices;  ///< allowed values for String, empty = any
  bool given = false;    ///< set by a file or an override (not its declared default)
};

class ParamSet {
 public:
  void declare(ParamDecl d);
  bool has(const std::string& key) const { return index_.count(key) != 0; }
  const ParamDecl& decl(const std::string& key) const;
  const std::vector<ParamDecl>& all() const { return decls_; }

  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  Vec3Value vec3(const std::string& key) const;
  bool is_set(const std::string& key) const;

  /// Set from a typed value; `source` names the file (or "--set") for errors.
  void set(const std::string& key, const ParamValue& v, const std::string& source);
  /// Set from text as given on the command line: "key=value".
  void set_from_text(const std::string& assignment, const std::string& source);

 private:
  std::vector<ParamDecl> decls_;
  std::map<std::string, std::size_t> index_;
  ParamDecl& mut(const std::string& key, const std::string& source);
};

/// Text of a value as a user would type it (TOML-ish); shortest round-trip for reals.
std::string to_text(const ParamValue& v);
std::string type_name(ParamType t);
/// Shortest decimal form that reads back to exactly the same double.
std::string format_double(double x);

/// Field-list helper: declares or reads a struct field under a key.
/// Usage in a struct:  template <class V> void fields(V& v) { v("robot.a", a, "m", 0.1, 10, "body length"); }
struct ParamDeclarer {
  ParamSet& set;
  void operator()(const std::string& k, double& f, const char* unit, double lo, double hi, const char* doc) {
    set.declare({k, ParamType::Real, f, unit, lo, hi, doc, false, {}});
  }
  void operator()(const std::string& k, std::int64_t& f, const char* unit, double lo, double hi, const char* doc) {
    set.declare({k, ParamType::Int, f, unit, lo, hi, doc, false, {}});
  }
  void operator()(const std::string& k, bool& f, const char* doc) {
    set.declare({k, ParamType::Bool, f, "-", 0, 1, doc, false, {}});
  }
  void operator()(const std::string& k, std::string& f, const char* doc, std::vector<std::string> choices = {}) {
    set.declare({k, ParamType::String, f, "-", 0, 0, doc, false, std::move(choices)});
  }
  void operator()(const std::string& k, Vec3Value& f, const char* unit, double lo, double hi, const char* doc) {
    set.declare({k, ParamType::Vec3, f, unit, lo, hi, doc, false, {}});
  }
  void operator()(const std::string& k, std::optional<double>& f, const char* unit, double lo, double hi, const char* doc) {
    ParamDecl d{k, ParamType::Real, std::monostate{}, unit, lo, hi, doc, true, {}};
    if (f) d.value = *f;
    set.declare(d);
  }
};

struct ParamReader {
  const ParamSet& set;
  void operator()(const std::string& k, double& f, const char*, double, double, const char*) { f = set.real(k); }
  void operator()(const std::string& k, std::int64_t& f, const char*, double, double, const char*) { f = set.integer(k); }
  void operator()(const std::string& k, bool& f, const char*) { f = set.boolean(k); }
  void operator()(const std::string& k, std::string& f, const char*, std::vector<std::string> = {}) { f = set.string(k); }
  void operator()(const std::string& k, Vec3Value& f, const char*, double, double, const char*) { f = set.vec3(k); }
  void operator()(const std::string& k, std::optional<double>& f, const char*, double, double, const char*) {
    f = set.is_set(k) ? std::optional<double>(set.real(k)) : std::nullopt;
  }
};

template <class T>
void declare_fields(ParamSet& set, T defaults) {
  ParamDeclarer d{set};
  defaults.fields(d);
}
template <class T>
T read_fields(const ParamSet& set) {
  T t{};
  ParamReader r{set};
  t.fields(r);
  return t;
}

/// Applies a TOML file to the set: nested tables flatten to dotted keys.
/// Keys listed in `skip` (top-level) are ignored (e.g. "manoeuvre", "robot_file").
/// Throws InputError naming the file and key on unknown keys, wrong types, out-of-range values.
void apply_toml_file(ParamSet& set, const std::string& path, const std::vector<std::string>& skip = {});

}  // namespace hexclimb
