#pragma once
// Hashes used by the runner: counter-based seed/sample streams and content digests.
//
// Counter-based means every number is a pure function of (sweep seed, counters):
// run i's seed or sample coordinate never depends on which thread computed it,
// in which order, or what was computed before.
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

namespace hexclimb::runner {

/// SplitMix64 finaliser: a bijective 64-bit mix with full avalanche.
std::uint64_t mix64(std::uint64_t x);

/// Hash of a sequence of 64-bit counters under a stream tag (e.g. "seed", "lhs").
/// Each counter is absorbed by xor-then-mix, so (1, 2) and (2, 1) differ.
std::uint64_t counter_hash(std::uint64_t key, std::string_view tag, std::initializer_list<std::uint64_t> counters);

/// Uniform double in [0, 1) from the top 53 bits of a hash.
double unit_interval(std::uint64_t h);

/// Seed of run (point, replicate) of a sweep: counter_hash(sweep_seed, "run-seed", {point, replicate}),
/// reduced to 63 bits so that it is stored as a non-negative SQLite INTEGER.
std::uint64_t derive_run_seed(std::uint64_t sweep_seed, std::uint64_t point, std::uint64_t replicate);

/// SHA-1 of a byte string as 40 lower-case hex digits (content identity, not security).
std::string sha1_hex(std::string_view bytes);

}  // namespace hexclimb::runner
