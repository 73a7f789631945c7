#pragma once
// The report's margins section (`hexclimb margin`, experiments/margin/margin.hpp): for a
// sweep whose runs have margins, a map of the median margin per cell over its successful
// runs, and per run the margin of every stage (a push), the weakest stage marked.
#include <cstdint>
#include <string>

#include "analysis/report.hpp"

namespace hexclimb::analysis {

/// True if `sweep` holds the evaluations of a margin search (table margin_sweeps).
bool is_margin_sweep(runner::Db& db, std::int64_t sweep);

/// The HTML of the section ("" when no margin perturbs the sweep's runs).  `x_key`,
/// `y_key`: the map's axes (the feasibility map's); empty: no map, the per-run tables only.
/// A run's margin in a cell is its value (a push: the minimum over its stages); the cell
/// shows the median over its runs with a margin, and counts the others (non_monotone,
/// no_failure, budget).
std::string margins_section(runner::Db& db, const SweepData& d, const std::string& x_key, const std::string& y_key);

}  // namespace hexclimb::analysis
