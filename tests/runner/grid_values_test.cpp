// Grid axes given as { start, stop, count }: their points are the decimals a user would write
// (grid_decimal(), experiments/runner/sweep_spec.hpp), so that an equality query on a printed
// value finds its runs.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "experiments/runner/store.hpp"
#include "experiments/runner/sweep_spec.hpp"
#include "runner_helpers.hpp"

using namespace hexclimb;
using namespace hexclimb::runner;
using namespace hexclimb::test;
namespace fs = std::filesystem;

namespace {
// Significant digits of a decimal as format_double() writes it ("1.55": 3, "1e-05": 1, "1.0": 1).
int significant_digits(const std::string& text) {
  std::string m = text.substr(0, text.find_first_of("eE"));
  std::string digits;
  for (char c : m)
    if (c >= '0' && c <= '9') digits += c;
  const auto first = digits.find_first_not_of('0');
  if (first == std::string::npos) return 1;
  digits = digits.substr(first);
  digits.erase(digits.find_last_not_of('0') + 1);
  return int(digits.size());
}

struct ShippedAxis {
  std::string sweep, key;
  std::vector<double> values;
  AxisScale scale;
};

std::vector<ShippedAxis> shipped_axes() {
  std::vector<ShippedAxis> out;
  for (const auto& e : fs::directory_iterator(fs::path(HEXCLIMB_SOURCE_DIR) / "configs/sweeps")) {
    if (e.path().extension() != ".toml") continue;
    const SweepSpec s = load_sweep_file(e.path().string());
    for (const GridAxis& a : s.grid) {
      if (!a.expanded) continue;
      ShippedAxis ax{e.path().filename().string(), a.key, {}, a.scale};
      for (const ParamValue& v : a.values) ax.values.push_back(std::get<double>(v));
      out.push_back(std::move(ax));
    }
  }
  return out;
}
}  // namespace

TEST(GridValues, PointsAreTheShortestDecimalWithinTheTolerance) {
  EXPECT_EQ(significant_digits("1.55"), 3);
  EXPECT_EQ(significant_digits("0.0125"), 3);
  EXPECT_EQ(significant_digits("1e-05"), 1);
  EXPECT_EQ(significant_digits("1200.0"), 2);
  EXPECT_EQ(significant_digits("0.3333333333333333"), 16);
  // What start + i (stop - start) / (count - 1) gives on the shipped axes, and the decimals stored.
  EXPECT_EQ(grid_decimal(1.5499999999999998, 2.0), 1.55);
  EXPECT_EQ(grid_decimal(1.2000000000000002, 1.3), 1.2);
  EXPECT_EQ(grid_decimal(0.8999999999999999, 1.3), 0.9);
  EXPECT_EQ(grid_decimal(0.21999999999999997, 0.3), 0.22);
  EXPECT_EQ(grid_decimal(1234567.0000000002, 2e6), 1234567.0);  // a large magnitude: relative
  EXPECT_EQ(grid_decimal(2.5000000000000004e-7, 0), 2.5e-7);      // a log axis: relative to the point
  EXPECT_EQ(grid_decimal(2.5e-10, 1.0), 2.5e-10);                 // far from zero at 1e-12 of the axis
  EXPECT_EQ(grid_decimal(1.3877787807814457e-17, 0.2), 0.0);      // -0.1 + 0.3 / 3: zero
  // No decimal of at most 10 digits within 1e-12: the computed value itself.
  EXPECT_EQ(grid_decimal(1.0 / 3, 1.0), 1.0 / 3);
  EXPECT_EQ(grid_decimal(2.0 / 3, 1.0), 2.0 / 3);
  EXPECT_EQ(grid_decimal(1.0009765625, 2.0), 1.0009765625);  // 1 + 1/1024: exact, 11 digits

  const std::string head = "name = \"g\"\nscenario = \"s.toml\"\nseed = 1\n[grid]\n";
  SweepSpec s = parse_sweep_text(head + "\"fake.a\" = { start = 1.4, stop = 2.0, count = 13 }\n"
                                        "\"fake.b\" = { start = 0.0, stop = 1.0, count = 4 }\n"
                                        "\"fake.c\" = { start = -0.1, stop = 0.2, count = 4 }\n"
                                        "\"fake.d\" = { start = 0.001, stop = 1000.0, count = 7, scale = \"log\" }\n",
                                 "g.toml");
  ASSERT_EQ(s.grid.size(), 4u);
  std::vector<double> a;
  for (const auto& v : s.grid[0].values) a.push_back(std::get<double>(v));
  EXPECT_EQ(a, (std::vector<double>{1.4, 1.45, 1.5, 1.55, 1.6, 1.65, 1.7, 1.75, 1.8, 1.85, 1.9, 1.95, 2.0}));
  EXPECT_EQ(std::get<double>(s.grid[1].values[1]), 1.0 / 3);  // a step of 1/3: as computed
  EXPECT_EQ(std::get<double>(s.grid[1].values[2]), 2.0 / 3);
  std::vector<double> c, d;
  for (const auto& v : s.grid[2].values) c.push_back(std::get<double>(v));
  for (const auto& v : s.grid[3].values) d.push_back(std::get<double>(v));
  EXPECT_EQ(c, (std::vector<double>{-0.1, 0.0, 0.1, 0.2}));
  EXPECT_EQ(d, (std::vector<double>{0.001, 0.01, 0.1, 1.0, 10.0, 100.0, 1000.0}));
}

// Every shipped sweep's { start, stop, count } axes print as short decimals (all their steps
// are decimal), each within the tolerance of start + i (stop - start) / (count - 1).
TEST(GridValues, ShippedAxesAreShortDecimals) {
  const auto axes = shipped_axes();
  ASSERT_GE(axes.size(), 5u);
  bool ledge = false;
  for (const auto& ax : axes) {
    const double a = ax.values.front(), b = ax.values.back();
    const std::size_t n = ax.values.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double x = ax.values[i];
      EXPECT_LE(significant_digits(format_double(x)), 10) << ax.sweep << " " << ax.key << ": " << format_double(x);
      if (ax.scale == AxisScale::Linear && n > 1) {
        EXPECT_LE(std::fabs(x - (a + (b - a) * double(i) / double(n - 1))), 1e-12 * std::max(std::fabs(a), std::fabs(b)))
            << ax.sweep << " " << ax.key << " point " << i;
      }
    }
    if (ax.sweep == "pole_ledge_side.toml" && ax.key == "ledge.delta_a") {
      ledge = true;
      EXPECT_EQ(ax.values[3], 1.55);
      EXPECT_EQ(ax.values[8], 1.8);
    }
    if (ax.sweep == "pole_ledge_side.toml" && ax.key == "contact.friction") {
      EXPECT_EQ(ax.values[4], 1.2);
    }
  }
  EXPECT_TRUE(ledge) << "configs/sweeps/pole_ledge_side.toml has no ledge.delta_a axis { start, stop, count }";
}

// The same axes in a stored sweep (the fake engine: the storage path of every sweep, without
// physics): `WHERE p_fake_a = 1.2`, the point as a user writes it, finds every run of it.
TEST(GridValues, AnEqualityQueryFindsEveryPointOfEveryShippedAxis) {
  for (const auto& ax : shipped_axes()) {
    ASSERT_GE(ax.values.front(), 0.0) << ax.sweep << " " << ax.key << ": outside the fake engine's fake.a range";
    ASSERT_LE(ax.values.back(), 10.0) << ax.sweep << " " << ax.key << ": outside the fake engine's fake.a range";
    TempDir d;
    const auto f = write_sweep(d.path, "replicates = 2\n[grid]\n\"fake.a\" = { start = " + format_double(ax.values.front()) +
                                           ", stop = " + format_double(ax.values.back()) + ", count = " +
                                           std::to_string(ax.values.size()) +
                                           (ax.scale == AxisScale::Log ? ", scale = \"log\"" : "") +
                                           " }\n\"fake.b\" = [0.5, 1.0]\n");
    const auto db = (d.path / "g.sqlite").string();
    EXPECT_EQ(sweep(f, db, 1).executed, 4 * ax.values.size());
    Db r = open_store_read_only(db);
    // The point as a user writes it: start + i (stop - start) / (count - 1) to 10 digits.
    const double a = ax.values.front(), b = ax.values.back();
    const std::size_t n = ax.values.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double t = n > 1 ? double(i) / double(n - 1) : 0.0;
      char typed[32];
      std::snprintf(typed, sizeof typed, "%.10g",
                    ax.scale == AxisScale::Linear ? a + (b - a) * t : std::exp(std::log(a) + (std::log(b) - std::log(a)) * t));
      EXPECT_EQ(r.scalar_int(std::string("SELECT count(*) FROM runs WHERE p_fake_a = ") + typed), 4)
          << ax.sweep << " " << ax.key << " = " << typed << " (stored " << format_double(ax.values[i]) << ")";
    }
    EXPECT_EQ(r.scalar_int("SELECT count(DISTINCT p_fake_a) FROM runs"), std::int64_t(ax.values.size()));
  }
}
