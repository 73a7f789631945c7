// Figure building blocks of the report: contour, colour scales, escaping, map markup.
#include <cmath>
#include <regex>

#include <gtest/gtest.h>

#include "analysis/svg.hpp"

using namespace hexclimb::analysis::svg;

namespace {
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(MarchingSquares, StepBetweenColumnsGivesOneLineHalfwayBetweenTheirCentres) {
  // 3 × 2 grid, index i·ny + j: column 0 fails, columns 1 and 2 succeed.
  const std::vector<double> v{0, 0, 1, 1, 1, 1};
  const std::vector<bool> ok(6, true);
  const auto segs = marching_squares(v, ok, 3, 2, 0.5);
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].x0, 0.5);
  EXPECT_DOUBLE_EQ(segs[0].x1, 0.5);
  EXPECT_DOUBLE_EQ(std::min(segs[0].y0, segs[0].y1), 0.0);
  EXPECT_DOUBLE_EQ(std::max(segs[0].y0, segs[0].y1), 1.0);
}

TEST(MarchingSquares, InterpolatesLinearlyAlongAnEdge) {
  const std::vector<double> v{0.0, 0.0, 1.0, 1.0};  // 2 × 2
  const auto segs = marching_squares(v, std::vector<bool>(4, true), 2, 2, 0.25);
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_DOUBLE_EQ(segs[0].x0, 0.25);
  EXPECT_DOUBLE_EQ(segs[0].x1, 0.25);
}

TEST(MarchingSquares, NoLineWhenAllOnOneSideAndNoneThroughCellsWithoutData) {
  EXPECT_TRUE(marching_squares({0.9, 0.8, 0.7, 0.6}, std::vector<bool>(4, true), 2, 2, 0.5).empty());
  EXPECT_TRUE(marching_squares({0.1, 0.2, 0.3, 0.4}, std::vector<bool>(4, true), 2, 2, 0.5).empty());
  // The same step as above, but a cell of the only square has no runs.
  EXPECT_TRUE(marching_squares({0, 0, 1, 1}, {true, false, true, true}, 2, 2, 0.5).empty());
  // A single row or column has no squares.
  EXPECT_TRUE(marching_squares({0, 1, 0}, std::vector<bool>(3, true), 3, 1, 0.5).empty());
}

TEST(MarchingSquares, SaddleIsResolvedByTheCentreValue) {
  // Corners a (0,0) = 1, b (1,0) = 0, c (1,1) = 1, d (0,1) = 0; index i·2 + j: a, d, b, c.
  const auto joined = marching_squares({1.0, 0.0, 0.0, 1.0}, std::vector<bool>(4, true), 2, 2, 0.5);
  ASSERT_EQ(joined.size(), 2u);  // centre 0.5 ≥ level: a and c joined, b and d cut off
  for (const auto& s : joined) {
    const double mx = 0.5 * (s.x0 + s.x1), my = 0.5 * (s.y0 + s.y1);
    EXPECT_TRUE((mx > 0.5 && my < 0.5) || (mx < 0.5 && my > 0.5)) << mx << " " << my;
  }
  const auto split = marching_squares({1.0, 0.0, 0.0, 1.0}, std::vector<bool>(4, true), 2, 2, 0.6);
  ASSERT_EQ(split.size(), 2u);  // centre 0.5 < level: a and c cut off
  for (const auto& s : split) {
    const double mx = 0.5 * (s.x0 + s.x1), my = 0.5 * (s.y0 + s.y1);
    EXPECT_TRUE((mx < 0.5 && my < 0.5) || (mx > 0.5 && my > 0.5)) << mx << " " << my;
  }
}

TEST(ColourScale, ViridisHasItsEndStopsAndRisesMonotonicallyInLightness) {
  EXPECT_EQ(hex(viridis(0)), "#440154");
  EXPECT_EQ(hex(viridis(1)), "#fde725");
  EXPECT_EQ(hex(viridis(0.5)), "#21918c");
  EXPECT_EQ(viridis(-1), viridis(0));
  EXPECT_EQ(viridis(2), viridis(1));
  // Prints in grey: luminance strictly increasing, so every value keeps its own grey level.
  double prev = -1;
  for (int k = 0; k <= 100; ++k) {
    const double l = luminance(viridis(k / 100.0));
    EXPECT_GT(l, prev) << "t = " << k / 100.0;
    prev = l;
  }
}

TEST(ColourScale, DivergingIsWhiteAtZeroAndDistinctAtTheEnds) {
  EXPECT_EQ(hex(diverging(0)), "#f7f7f7");
  EXPECT_EQ(hex(diverging(-1)), "#b35806");
  EXPECT_EQ(hex(diverging(1)), "#542788");
  EXPECT_LT(luminance(diverging(0.8)), luminance(diverging(0.2)));
  EXPECT_LT(luminance(diverging(-0.8)), luminance(diverging(-0.2)));
}

TEST(ColourScale, OutcomesHaveDistinctColours) {
  std::vector<std::string> names{"success", "slip", "fall", "collision", "unreachable", "timeout", "numerical", "error"};
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = i + 1; j < names.size(); ++j)
      EXPECT_NE(outcome_colour(names[i]), outcome_colour(names[j])) << names[i] << " " << names[j];
}

TEST(Svg, EscapesMarkupInTextAndAttributes) {
  EXPECT_EQ(escape("a<b & \"c\" > 'd'"), "a&lt;b &amp; &quot;c&quot; &gt; &#39;d&#39;");
  EXPECT_EQ(num(1.0), "1");
  EXPECT_EQ(num(2.345), "2.35");
  EXPECT_EQ(num(-0.001), "0");
}

TEST(Svg, MapHasOneRectPerCellWithItsDataTooltipAndMarks) {
  MapSpec m;
  m.id = "m";
  m.x_title = "x [m]";
  m.y_title = "y <odd>";
  m.x_labels = {"1", "2", "3"};
  m.y_labels = {"a", "b"};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) {
      MapCell c;
      c.x_bin = i;
      c.y_bin = j;
      c.fill = viridis(i / 2.0);
      c.few = i == 1;
      c.empty = i == 2 && j == 1;
      c.tooltip = "cell " + std::to_string(i) + "," + std::to_string(j) + " <&>";
      c.data = {{"n", std::to_string(i + j)}};
      m.cells.push_back(c);
    }
  m.contour = {{0.5, 0, 0.5, 1}};
  m.legend.scale = &viridis;
  const std::string s = render_map(m);
  EXPECT_EQ(count(s, "<rect class=\"cell"), 6u);
  EXPECT_EQ(count(s, "few-runs"), 2u);
  EXPECT_EQ(count(s, " empty\""), 1u);
  EXPECT_EQ(count(s, "<title>cell "), 6u);
  EXPECT_NE(s.find("&lt;&amp;&gt;"), std::string::npos);
  EXPECT_EQ(s.find("<&>"), std::string::npos);
  EXPECT_NE(s.find("y &lt;odd&gt;"), std::string::npos);
  EXPECT_NE(s.find("class=\"contour-line\""), std::string::npos);
  // Cell (0, 0) is bottom-left: y = top + (ny − 1)·cell_h.
  const MapLayout L = layout_of(m);
  std::smatch mt;
  ASSERT_TRUE(std::regex_search(s, mt, std::regex("<rect class=\"cell\" x=\"([0-9.]+)\" y=\"([0-9.]+)\"")));
  EXPECT_DOUBLE_EQ(std::stod(mt[1]), L.left);
  EXPECT_DOUBLE_EQ(std::stod(mt[2]), L.top + L.cell_h);
}

TEST(Svg, CellTextsAreDrawnForAllCellsOrForNone) {
  MapSpec m;
  m.id = "t";
  m.x_labels = {"1", "2"};
  m.y_labels = {"a"};
  m.target_width_px = 2 * 40;  // 40 px cells
  m.legend.scale = &viridis;
  for (int i = 0; i < 2; ++i) {
    MapCell c;
    c.x_bin = i;
    c.text = "12";
    m.cells.push_back(c);
  }
  EXPECT_EQ(count(render_map(m), "class=\"cell-text"), 2u);
  m.cells[1].text = "a much longer text than fits";
  EXPECT_EQ(count(render_map(m), "class=\"cell-text"), 0u);
}

namespace {
/// cx of the <circle> of every point group, in order.
std::vector<double> point_xs(const std::string& svg) {
  std::vector<double> xs;
  const std::regex c("<circle cx=\"([0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), c); it != std::sregex_iterator(); ++it)
    xs.push_back(std::stod((*it)[1]));
  return xs;
}
IntervalChart chart_at(const std::vector<double>& xs) {
  IntervalChart ch;
  ch.id = "c";
  for (double x : xs) {
    IntervalPoint p;
    p.label = std::to_string(x);
    p.x = x;
    p.value = 0.5;
    p.lo = 0.2;
    p.hi = 0.8;
    ch.points.push_back(p);
  }
  return ch;
}
}  // namespace

TEST(IntervalChart, LogAxisPlacesPointsByLogValueCategoricalEqually) {
  auto ch = chart_at({1, 2, 4, 100});
  const std::string cat = render_interval_chart(ch);
  EXPECT_NE(cat.find("data-x-scale=\"categorical\""), std::string::npos);
  auto xs = point_xs(cat);
  ASSERT_EQ(xs.size(), 4u);
  EXPECT_NEAR(xs[1] - xs[0], xs[3] - xs[2], 0.02);  // equally spaced
  ch.numeric = NumericAxis{1, 100, true};
  const std::string log = render_interval_chart(ch);
  EXPECT_NE(log.find("data-x-scale=\"log\""), std::string::npos);
  xs = point_xs(log);
  ASSERT_EQ(xs.size(), 4u);
  EXPECT_NEAR(xs[1] - xs[0], xs[2] - xs[1], 0.02);  // 1 → 2 → 4: equal steps in log
  EXPECT_NEAR((xs[3] - xs[0]) / (xs[1] - xs[0]), std::log(100.0) / std::log(2.0), 0.01);
  // Ticks at the decades 1, 10, 100, not at the point labels.
  EXPECT_NE(log.find(">10</text>"), std::string::npos);
  EXPECT_EQ(log.find(">4.000000</text>"), std::string::npos);
}

TEST(IntervalChart, LogTicks) {
  EXPECT_EQ(log_ticks(1, 1000), (std::vector<double>{1, 10, 100, 1000}));
  EXPECT_EQ(log_ticks(0.15, 1.5), (std::vector<double>{0.2, 0.5, 1}));
  EXPECT_EQ(log_ticks(50, 400), (std::vector<double>{50, 100, 200}));
  EXPECT_LE(log_ticks(1e-12, 1e12).size(), 9u);
}
