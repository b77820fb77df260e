#pragma once
// Run-out analysis of a granular deposit (docs/runout_analysis.md), host side.
//
// Frame: the column axis is vertical through the cross-section's centroid
// (axis_x, axis_y); a direction angle theta is measured in the horizontal
// plane, counter-clockwise from +x, in radians.
//
// The deposit rule (documented here and configurable through DepositRule):
//  1. Grains are linked when their centres are closer than
//     link_factor * (radius_a + radius_b). The deposit is the connected cluster
//     holding the most grains; grains of other clusters (ballistic grains,
//     isolated rollers) are excluded from R_inf.
//  2. In plan view each deposit grain is a disc of its radius. R_inf(theta) is
//     the farthest point of the ray from the axis along theta that lies in a
//     deposit grain's disc: the deposit's outer edge on that ray. (A sector
//     rule — the farthest centre within +-w of theta — depends on w and finds
//     nothing when grains are coarse; the ray rule has no parameter.)
//  3. A ray that meets no deposit grain has no run-out (reported as NaN).
// Beside it, as a check of how much R_inf owes to the rule, a sector rule:
// the given quantile of the deposit grains' outer radial distances
// (|centre - axis| in plan + radius) among the grains whose centre lies
// within +-half_width of theta. A single grain that leaves or rejoins the
// front moves a high quantile by little, the ray's farthest point by a grain.
#include <cstddef>
#include <optional>
#include <vector>

namespace talus::analysis {

struct GrainPoint {
  double x, y, z;  // centre of mass [m]
  double radius;   // bounding (or equivalent) radius [m]
};

struct DepositRule {
  double link_factor = 1.2;  // link when |c_a - c_b| < link_factor (r_a + r_b)
};

// Flags (1 = in the deposit) per grain, by rule 1. Cost O(N) with a cell grid.
std::vector<unsigned char> deposit_membership(const std::vector<GrainPoint>& grains, const DepositRule& rule);

// R_inf(theta) by rules 2 and 3; `in_deposit` from deposit_membership.
double runout_along(const std::vector<GrainPoint>& grains, const std::vector<unsigned char>& in_deposit,
                    double axis_x, double axis_y, double theta);

// The sector rule above; NaN where no deposit grain's centre is in the sector.
// The quantile is the nearest-rank one: the ceil(q n)-th smallest of n.
double runout_in_sector(const std::vector<GrainPoint>& grains, const std::vector<unsigned char>& in_deposit,
                        double axis_x, double axis_y, double theta, double half_width, double quantile);

// Fraction of grains (all grains, as the paper's figures) whose centre's angle
// lies in each of `bins` equal sectors (theta_k, theta_k + 2 pi / bins],
// theta_k = k 2 pi / bins. The paper uses 100 bins of 3.6°.
std::vector<double> polar_histogram(const std::vector<GrainPoint>& grains, double axis_x, double axis_y,
                                    int bins = 100);

// Height map of a deposit on a square grid (for contour plots): cell (i, j)
// covers [x0 + i h, x0 + (i+1) h) x [y0 + j h, y0 + (j+1) h) and holds the
// highest grain top (z + radius) whose centre lies in it, NaN where none does.
struct HeightMap {
  double x0 = 0, y0 = 0, cell = 0;
  int nx = 0, ny = 0;
  std::vector<double> top;  // nx * ny, row-major in x: top[j * nx + i]
};
HeightMap deposit_height_map(const std::vector<GrainPoint>& grains, const std::vector<unsigned char>& in_deposit,
                             double cell);

// Dimensionless measures of one direction (docs/runout_analysis.md).
struct DirectionMeasures {
  double theta;          // [rad]
  double R_i;            // initial radius along theta [m]
  double R_inf;          // final run-out along theta [m]
  double alpha;          // H / R_i
  double alpha_eff;      // alpha * sqrt(1 / (mu_w + beta mu_p))
  double Rn;             // (R_inf - R_i) / R_i
  double Rt;             // (R_inf - R_i) / R_equiv
  double fss_y;          // Rt (R_i/d)^(beta1/nu)
  std::optional<double> fss_x;  // (alpha_eff - alpha_c_inf) (R_i/d)^(1/nu), only when alpha_c_inf is given
};

struct ScalingParameters {
  double mu_w = 0.4;
  double mu_p = 0.4;
  double beta = 2.0;
  double nu = 1.39;
  double beta1 = 0.28;
  std::optional<double> alpha_c_inf;  // transitional alpha_eff for infinite size; no default in the paper
};

DirectionMeasures measure_direction(double theta, double R_i, double R_inf, double height, double R_equiv,
                                    double grain_size, const ScalingParameters& scaling);

}  // namespace talus::analysis
