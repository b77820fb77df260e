#pragma once
// What a run will cost in wall time, from measurements of `talus bench`
// (particle-steps/s of a shape family on a device), kept as [[measurement]]
// tables in a TOML file: bench/cost_model.toml in the source tree, or the
// file $TALUS_COST_MODEL names. `talus bench --record-cost` appends to it;
// `talus inspect` and `talus run` predict from it.
//
// A prediction uses the measurements of the same device, backend and shape
// family; on a host backend one of another thread count counts, scaled by
// the ratio of threads. Of those, the ones within a factor 4 of the scene's
// grain count (else all, said to be extrapolated). The rate a step reaches
// depends on the flow (a fresh packing, a collapse, a deposit), so the
// prediction is the range between the slowest and the fastest of them.
#include <cstdint>
#include <string>
#include <vector>

namespace talus::io {

struct CostMeasurement {
  std::string device, backend, family, scene, scene_hash, commit, date;
  std::int64_t threads = 0, grains = 0;
  double particle_steps_per_second = 0;
  bool mid_flow = false;  // timed from a checkpoint
};

// The file predictions read and --record-cost writes: $TALUS_COST_MODEL, else
// SOURCE_DIR/bench/cost_model.toml (the measurements recorded with talus).
std::string cost_model_path(const std::string& source_dir);

// Throws std::runtime_error naming the file and the entry when the file
// exists but cannot be read; a missing file holds no measurement.
std::vector<CostMeasurement> read_cost_model(const std::string& path);
// Appends one [[measurement]] (creates the file with a header if needed).
void append_cost_measurement(const std::string& path, const CostMeasurement& m);

struct CostPrediction {
  bool known = false;
  double low_seconds = 0, high_seconds = 0;  // for the steps given
  double rate_low = 0, rate_high = 0;        // particle-steps/s of the measurements used
  int measurements = 0;
  std::int64_t grains_low = 0, grains_high = 0;  // of the measurements used
  bool extrapolated = false;                    // none within a factor 4 of the grain count
  bool thread_scaled = false;                   // some measured on another thread count
};

CostPrediction predict_cost(const std::vector<CostMeasurement>& measurements, const std::string& device,
                            const std::string& backend, std::int64_t threads, const std::string& family,
                            std::int64_t grains, std::int64_t steps);

// One line for a summary: "about 12m to 20m for at most N steps (from ...)",
// or how to get a measurement.
std::string format_cost(const CostPrediction& p, std::int64_t steps, bool at_most, const std::string& device,
                        const std::string& backend, const std::string& family, const std::string& path);

}  // namespace talus::io
