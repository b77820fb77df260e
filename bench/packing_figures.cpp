// Paper-size Voronoi column packings: generation time and packing report.
// Usage: talus_packing_figures [H_cm ...]   (default 10 50)
// Prints, per cross-section (square 5 cm, triangle 6 cm, rectangles 6x3 and
// 8x2 cm) and height, the wall and CPU time of generate_voronoi_packing and
// its report.
#include "core/packing_report.hpp"
#include "core/voronoi_packing.hpp"

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

int main(int argc, char** argv) {
  using talus::core::CrossSection;
  std::vector<double> heights_cm;
  for (int i = 1; i < argc; ++i) heights_cm.push_back(std::atof(argv[i]));
  if (heights_cm.empty()) heights_cm = {10.0, 50.0};
  const std::vector<std::pair<std::string, CrossSection>> sections = {
      {"square 5 cm", CrossSection::square(0.05)},
      {"triangle 6 cm", CrossSection::triangle(0.06)},
      {"rectangle 6x3 cm", CrossSection::rectangle(0.06, 0.03)},
      {"rectangle 8x2 cm", CrossSection::rectangle(0.08, 0.02)}};
  for (double h : heights_cm) {
    if (!(h > 0.0)) {
      std::fprintf(stderr, "talus_packing_figures: heights are in cm and must be > 0\n");
      return 2;
    }
    for (const auto& [name, section] : sections) {
      talus::core::PackingParams p;
      p.section = section;
      p.height = 0.01 * h;
      const std::clock_t c0 = std::clock();
      const auto t0 = std::chrono::steady_clock::now();
      const auto packing = talus::core::generate_voronoi_packing(p);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      const auto report = talus::core::make_packing_report(packing);
      std::printf("== %s, H = %g cm, d = 0.2 cm, seed %llu: %.2f s wall, %.2f s CPU (all threads)\n%s",
                  name.c_str(), h, static_cast<unsigned long long>(p.seed), seconds, cpu_seconds,
                  talus::core::format_packing_report(report).c_str());
    }
  }
  return 0;
}
