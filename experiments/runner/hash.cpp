#include "experiments/runner/hash.hpp"

#include <cmath>
#include <cstdio>

#include <boost/uuid/detail/sha1.hpp>

namespace hexclimb::runner {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t counter_hash(std::uint64_t key, std::string_view tag, std::initializer_list<std::uint64_t> counters) {
  // FNV-1a of the tag separates streams; every counter is then absorbed in order.
  std::uint64_t t = 0xcbf29ce484222325ULL;
  for (unsigned char c : tag) t = (t ^ c) * 0x100000001b3ULL;
  std::uint64_t h = mix64(key ^ mix64(t));
  for (std::uint64_t c : counters) h = mix64(h ^ mix64(c + 0x632be59bd9b4e019ULL));
  return h;
}

double unit_interval(std::uint64_t h) { return std::ldexp(double(h >> 11), -53); }

std::uint64_t derive_run_seed(std::uint64_t sweep_seed, std::uint64_t point, std::uint64_t replicate) {
  return counter_hash(sweep_seed, "run-seed", {point, replicate}) >> 1;
}

std::string sha1_hex(std::string_view bytes) {
  boost::uuids::detail::sha1 h;
  h.process_bytes(bytes.data(), bytes.size());
  boost::uuids::detail::sha1::digest_type d;
  h.get_digest(d);
  char out[41];
  for (int i = 0; i < 5; ++i) std::snprintf(out + 8 * i, 9, "%08x", static_cast<unsigned>(d[i]));
  return std::string(out, 40);
}

}  // namespace hexclimb::runner
