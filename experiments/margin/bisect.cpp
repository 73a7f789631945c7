#include "experiments/margin/bisect.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>

namespace hexclimb::margin {

namespace {

/// The search state: the bracket of the minimum over the directions searched so far.
struct Search {
  const SearchSpec& spec;
  const Evaluate& evaluate;
  SearchResult r;
  std::map<std::pair<double, int>, Evaluation> done;
  bool has_fail = false;

  /// The evaluation at (size, direction), from the ones done if it was; nullopt once the budget is spent.
  std::optional<Evaluation> eval(double size, int direction) {
    if (size == spec.s0) return parent();
    if (auto it = done.find({size, direction}); it != done.end()) return it->second;
    if (r.evaluations >= spec.budget) return std::nullopt;
    Evaluation e = evaluate(size, direction);
    e.size = size;
    e.direction = direction;
    ++r.evaluations;
    r.seen.push_back(e);
    done[{size, direction}] = e;
    return e;
  }
  Evaluation parent() const { return Evaluation{spec.s0, 0, true, spec.parent_key, "", ""}; }

  void set_ok(const Evaluation& e) { r.ok_size = e.size, r.ok = e; }
  void set_fail(const Evaluation& e) { r.fail_size = e.size, r.fail = e, has_fail = true; }

  /// Halves (ok, fail] in `direction` down to the tolerance.  False: the budget ran out.
  bool bisect(int direction) {
    while ((r.fail_size - r.ok_size) / 2 > spec.tol) {
      const double mid = r.ok_size + (r.fail_size - r.ok_size) / 2;
      if (!(mid > r.ok_size && mid < r.fail_size)) break;  // floating-point resolution reached
      const auto e = eval(mid, direction);
      if (!e) return false;
      e->success ? set_ok(*e) : set_fail(*e);
    }
    return true;
  }

  /// Searches direction `d`.  False: the budget ran out.
  bool direction(int d) {
    if (!has_fail) {  // no failure yet: the probes, from the unperturbed run up
      Evaluation ok = parent();
      for (double p : spec.probes) {
        const auto e = eval(p, d);
        if (!e) return false;
        if (e->success) {
          ok = *e;
          continue;
        }
        set_ok(ok);
        set_fail(*e);
        r.direction = d;
        return bisect(d);
      }
      set_ok(ok);  // survived every probe in this direction
      return true;
    }
    // A bracket (ok, fail] exists: this direction lowers the minimum only if it fails at ok.
    if (r.ok_size == spec.s0) return true;
    const auto e = eval(r.ok_size, d);
    if (!e) return false;
    if (e->success) return true;
    set_fail(*e);
    set_ok(parent());
    r.direction = d;
    return bisect(d);
  }

  /// The evaluations of the worst direction, with the parent, sorted by size, must read
  /// success … success, failure … failure.  If they do, the bracket is their step.
  bool monotone() {
    std::vector<Evaluation> line{parent()};
    for (const auto& e : r.seen)
      if (e.direction == r.direction) line.push_back(e);
    std::stable_sort(line.begin(), line.end(), [](const Evaluation& a, const Evaluation& b) { return a.size < b.size; });
    bool failed = false;
    for (const auto& e : line) {
      if (!e.success) failed = true;
      else if (failed) return false;
    }
    for (const auto& e : line)
      if (e.success) set_ok(e);
    for (auto it = line.rbegin(); it != line.rend(); ++it)
      if (!it->success) set_fail(*it);
    return true;
  }
};

}  // namespace

SearchResult find_margin(const SearchSpec& spec, const Evaluate& evaluate) {
  if (!(spec.tol > 0) || spec.directions < 1 || spec.probes.empty() ||
      !std::is_sorted(spec.probes.begin(), spec.probes.end()) || !(spec.probes.front() > spec.s0))
    throw std::logic_error("find_margin: probes must ascend from above s0, tol > 0, directions >= 1");
  Search s{spec, evaluate, {}, {}, false};
  s.r.fail_size = NAN;
  s.set_ok(s.parent());
  for (int d = 0; d < spec.directions; ++d)
    if (!s.direction(d)) {
      s.r.status = "budget";
      return s.r;
    }
  if (!s.has_fail) {
    s.r.status = "no_failure";
    return s.r;
  }
  // Monotonicity check: interior points of the final bracket, and one halfway between the
  // unperturbed run and the bracket, all in the worst direction.
  const double lo = s.r.ok_size, hi = s.r.fail_size;
  std::vector<double> checks;
  for (int i = 1; i <= spec.checks; ++i) checks.push_back(lo + (hi - lo) * i / (spec.checks + 1));
  if (lo > spec.s0) checks.push_back(spec.s0 + (lo - spec.s0) / 2);
  for (double c : checks)
    if (!s.eval(c, s.r.direction)) {
      s.r.status = "budget";
      return s.r;
    }
  s.r.status = s.monotone() ? "margin" : "non_monotone";
  return s.r;
}

}  // namespace hexclimb::margin
