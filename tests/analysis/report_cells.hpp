#pragma once
// The report tests' reading of a map: the data-* attributes of every cell rect of an SVG.
#include <map>
#include <regex>
#include <string>
#include <vector>

namespace hexclimb::analysis::test {

/// data-* attributes of every cell rect of an SVG, in document order.
inline std::vector<std::map<std::string, std::string>> cells_of(const std::string& svg) {
  std::vector<std::map<std::string, std::string>> out;
  const std::regex rect("<rect class=\"cell[^\"]*\"[^>]*>");
  const std::regex attr(" data-([a-z-]+)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), rect); it != std::sregex_iterator(); ++it) {
    std::map<std::string, std::string> a;
    const std::string tag = it->str();
    for (auto jt = std::sregex_iterator(tag.begin(), tag.end(), attr); jt != std::sregex_iterator(); ++jt)
      a[(*jt)[1]] = (*jt)[2];
    out.push_back(a);
  }
  return out;
}

}  // namespace hexclimb::analysis::test
