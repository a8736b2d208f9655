#pragma once
// ArcLengthTable: S(d, a, α) tabulated on a regular grid and read back by trilinear
// interpolation (Viaud & Yahia 1992, §5.1, eq. 14; §5.2 for the α ∈ [0, π] range).
//
// The paper's grid: d from 0.1 to 20.1 by 1, a from 0 to 10 by 1, α from 0 to π/2 by π/20
// (21 × 11 × 11 nodes), or α from 0 to π for wrinkles on a curved surface (21 × 11 × 21). The
// ranges and steps are Options; each range must be a whole number of steps. Node values are
// computed once, by adaptive Gauss–Legendre quadrature, for the segment family of
// Options::asymmetry (symmetric by default; BulgeAsymmetry::nasolabial() for folds), and
// stored as floats (4 bytes a node: 9.9 KiB for the paper grid, 18.9 KiB for the [0, π] one).
//
// lookup() clamps (d, a, α) to the table box and returns NaN for non-finite input; it does not
// allocate (precomputed strides, eight float loads). Because S is homogeneous of degree 1, a
// query outside the box in d or a is answered by scaling it into the box, with no error beyond
// the table's own: lookupScaled() does that. The inverse problem (find a, α for a target
// length) is solveBulge's (bulge_solver.h).

#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

#include "mimic/bulge/segment.h"
#include "mimic/util/expected.h"

namespace mimic {

class ArcLengthTable {
 public:
  struct Options {
    double dMin = 0.1, dMax = 20.1, dStep = 1.0;  // chord length, > 0
    double aMax = 10.0, aStep = 1.0;              // amplitude, from 0
    double alphaMax = std::numbers::pi / 2,
           alphaStep = std::numbers::pi / 20;  // angle, from 0, alphaMax <= π
    BulgeAsymmetry asymmetry{};                // segment family tabulated
    double quadratureTolerance = 1e-12;        // adaptive GL, relative
    size_t maxNodes = size_t(1) << 24;         // refuses absurd grids (64 MiB)

    // False (message names the field) for non-finite or non-positive steps, empty ranges,
    // ranges that are not a whole number of steps, alphaMax > π, an end angle μ·alphaMax > π,
    // or more than maxNodes nodes.
    bool validate(std::string* error) const;

    static Options paper2D() { return {}; }
    static Options paper3D() {
      Options o;
      o.alphaMax = std::numbers::pi;
      return o;
    }
    // The paper's 3D grid for an asymmetric segment family.
    static Options asymmetric(const BulgeAsymmetry& asymmetry = BulgeAsymmetry::nasolabial()) {
      Options o = paper3D();
      o.asymmetry = asymmetry;
      return o;
    }
  };

  struct BuildSummary {
    double seconds = 0.0;  // wall time to fill the nodes
    size_t bytes = 0;      // node storage
    size_t nodes = 0;
    int quadratureIntervals = 0;  // accepted adaptive intervals, all nodes together
  };

  // A slice at fixed (d, a): S as a function of α, piecewise linear between α nodes (exactly
  // what trilinear interpolation gives). Cheap to make, used by the inverse solver.
  struct AlphaSlice {
    const float* p00 = nullptr;  // rows of the four (d, a) corners, each alphaCount floats
    const float* p01 = nullptr;
    const float* p10 = nullptr;
    const float* p11 = nullptr;
    double w00 = 0, w01 = 0, w10 = 0, w11 = 0;
    double alphaStep = 1.0;
    int alphaCount = 0;

    double atNode(int k) const { return w00 * p00[k] + w01 * p01[k] + w10 * p10[k] + w11 * p11[k]; }
    double at(double alpha) const;  // clamped to [0, alphaMax]
  };

  struct ScaledLookup {
    double length = 0.0;
    double scale = 1.0;    // k with S(d, a, α) = k·S(d/k, a/k, α); 1 inside the box
    bool clamped = false;  // a/d beyond aMax/dMin (or α outside [0, alphaMax]): value clamped
  };

  // Builds the table; errors name the offending option.
  static Expected<ArcLengthTable> build(const Options& options);

  // Trilinear interpolation (eq. 14), coordinates clamped to the box; NaN for non-finite input.
  double lookup(double d, double a, double alpha) const;

  // Exact-by-homogeneity lookup for any d > 0, a >= 0: scales (d, a) into the box when needed.
  // Non-finite or negative input gives NaN.
  ScaledLookup lookupScaled(double d, double a, double alpha) const;

  // The α profile at (d, a), both clamped to the box.
  AlphaSlice alphaSlice(double d, double a) const;

  // Node value at indices (i: d, j: a, k: α); asserts they are in range.
  float node(int i, int j, int k) const;
  double dAt(int i) const { return options_.dMin + i * options_.dStep; }
  double aAt(int j) const { return j * options_.aStep; }
  double alphaAt(int k) const { return k * options_.alphaStep; }

  int dCount() const { return nd_; }
  int aCount() const { return na_; }
  int alphaCount() const { return nalpha_; }
  const Options& options() const { return options_; }
  const BuildSummary& buildSummary() const { return summary_; }
  // Largest amplitude-to-chord ratio the table reaches after scaling: aMax / dMin.
  double maxAmplitudeRatio() const { return options_.aMax / options_.dMin; }

 private:
  ArcLengthTable() = default;

  Options options_;
  BuildSummary summary_;
  std::vector<float> values_;  // index (i·na + j)·nalpha + k
  int nd_ = 0, na_ = 0, nalpha_ = 0;
  size_t strideD_ = 0, strideA_ = 0;
  double invDStep_ = 1.0, invAStep_ = 1.0, invAlphaStep_ = 1.0;
};

}  // namespace mimic
