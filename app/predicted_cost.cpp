// The "cost" line of talus inspect and talus run (io/cost_model.hpp), and
// the "study" lines (io/accuracy_findings.hpp).
#include <Kokkos_Core.hpp>

#include "app/commands.hpp"
#include "app/version.hpp"
#include "io/accuracy_findings.hpp"
#include "io/cost_model.hpp"
#include "kernels/backend_info.hpp"
#include "kernels/config.hpp"

namespace talus::app {

std::string predict_summary_cost(io::SceneSummary& summary, std::int64_t steps, bool at_most) {
  const std::string path = io::cost_model_path(TALUS_SOURCE_DIR);
  const std::string family = summary.shape_statistics.polyhedra > 0 ? "polyhedra" : "spheres";
  try {
    const std::vector<io::CostMeasurement> model = io::read_cost_model(path);
    const io::CostPrediction p = io::predict_cost(model, device_name(), default_execution_space(),
                                                  ExecSpace().concurrency(), family, summary.grains, steps);
    summary.cost_known = p.known;
    summary.cost_low_seconds = p.low_seconds;
    summary.cost_high_seconds = p.high_seconds;
    summary.cost = io::format_cost(p, steps, at_most, device_name(), default_execution_space(), family, path);
  } catch (const std::exception& error) {
    summary.cost = std::string("unknown: ") + error.what();
  }
  return "cost       " + summary.cost + "\n";
}

std::string study_summary(const io::Scene& scene) {
  const std::string path = io::accuracy_findings_path(TALUS_SOURCE_DIR);
  try {
    const auto findings = io::read_accuracy_findings(path);
    return findings ? io::format_study_neighbours(*findings, scene) : std::string();
  } catch (const std::exception& error) {
    return std::string("study      unknown: ") + error.what() + "\n";
  }
}

}  // namespace talus::app
