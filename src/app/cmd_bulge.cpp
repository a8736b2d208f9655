// mimic bulge length|solve: the wrinkle bulge's arc length S(d, a, α) and its inverse
// (Viaud & Yahia 1992, §5.1). Both read the paper's α ∈ [0, π] table (21 × 11 × 21), built at
// start-up in a few milliseconds; --lambda/--mu select an asymmetric segment family.
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "command.h"
#include "mimic/bulge/arc_length_table.h"
#include "mimic/bulge/bulge_solver.h"
#include "mimic/bulge/skin_age.h"

namespace mimic::app {
namespace {

using Json = nlohmann::json;
constexpr double kPi = std::numbers::pi;

struct FamilyArgs {
  double lambda = 1.0;
  double mu = 1.0;
};

struct LengthArgs {
  double d = 0.0, a = 0.0, alpha = 0.0;
  FamilyArgs family;
  bool json = false;
};

struct SolveArgs {
  double d = 0.0;
  std::optional<double> dReal, a, dInit, age;
  double emphasis = 1.0;
  SkinAgeParameters skin;
  double alphaMin = 0.0, alphaMax = kPi / 2;
  FamilyArgs family;
  bool noPolish = false;
  bool json = false;
};

void addFamilyOptions(CLI::App* sub, FamilyArgs& f) {
  sub->add_option("--lambda", f.lambda,
                  "Asymmetric segment: end tangent amplitude = lambda * a (default 1)");
  sub->add_option("--mu", f.mu, "Asymmetric segment: end tangent angle = mu * alpha (default 1)");
}

// The paper's 3D grid (α up to π) for the chosen family; α up to π/2 when μ > 1 keeps the
// end angle μα within π.
Expected<ArcLengthTable> makeTable(const FamilyArgs& f) {
  ArcLengthTable::Options o = ArcLengthTable::Options::paper3D();
  o.asymmetry = {f.lambda, f.mu};
  if (std::isfinite(f.mu) && f.mu > 1.0) o.alphaMax = kPi / 2;
  return ArcLengthTable::build(o);
}

Json gridJson(const ArcLengthTable& t) {
  return {t.dCount(), t.aCount(), t.alphaCount()};
}

std::string num(double v, int precision = 8) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

int runLength(const LengthArgs& args) {
  const char* cmd = "bulge length";
  const BulgeSegment segment{args.d, args.a, args.alpha, {args.family.lambda, args.family.mu}};
  std::string error;
  if (!segment.validate(&error)) return fail(cmd, error);
  Expected<ArcLengthTable> table = makeTable(args.family);
  if (!table) return fail(cmd, table.error().message);
  if (args.alpha > table->options().alphaMax)
    return fail(cmd, "alpha = " + num(args.alpha) + " is beyond the table's range [0, " +
                         num(table->options().alphaMax) + "]");
  const ArcLengthTable::ScaledLookup fromTable = table->lookupScaled(args.d, args.a, args.alpha);
  const ArcLengthSummary exact = bulgeArcLengthAdaptive(segment);
  const double gauss16 = bulgeArcLengthGauss16(segment);
  const Json j = {{"d", args.d},
                  {"a", args.a},
                  {"alpha", args.alpha},
                  {"lambda", args.family.lambda},
                  {"mu", args.family.mu},
                  {"table",
                   {{"length", fromTable.length},
                    {"scale", fromTable.scale},
                    {"clamped", fromTable.clamped},
                    {"grid", gridJson(*table)},
                    {"relative_error", (fromTable.length - exact.length) / exact.length}}},
                  {"adaptive", {{"length", exact.length}, {"converged", exact.converged}}},
                  {"gauss16", gauss16}};
  if (args.json) {
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::cout << "S(d=" << num(args.d) << ", a=" << num(args.a) << ", alpha=" << num(args.alpha)
            << ")" << (segment.asymmetry.isSymmetric() ? "" : " asymmetric") << '\n'
            << "  table     " << num(fromTable.length, 10) << "  (trilinear, " << table->dCount()
            << "x" << table->aCount() << "x" << table->alphaCount() << " grid, scale "
            << num(fromTable.scale) << (fromTable.clamped ? ", clamped" : "") << ")\n"
            << "  adaptive  " << num(exact.length, 10) << "  (adaptive Gauss-Legendre)\n"
            << "  gauss16   " << num(gauss16, 10) << "  (16-point Gauss-Legendre)\n";
  return kExitOk;
}

int runSolve(const SolveArgs& args) {
  const char* cmd = "bulge solve";
  if (!args.dReal && !(args.dInit && args.age))
    return fail(cmd, "give --dreal, or --dinit with --age", kExitUsage);
  double dReal = 0.0;
  if (args.dReal) {
    dReal = *args.dReal;
  } else {
    Expected<double> dilated = dilatedLength(*args.dInit, *args.age, args.skin, args.emphasis);
    if (!dilated) return fail(cmd, dilated.error().message);
    dReal = *dilated;
  }
  Expected<ArcLengthTable> table = makeTable(args.family);
  if (!table) return fail(cmd, table.error().message);
  BulgeQuery q;
  q.d = args.d;
  q.dReal = dReal;
  q.a = args.a ? *args.a : args.d;
  q.alphaMin = args.alphaMin;
  q.alphaMax = args.alphaMax;
  BulgeSolverOptions options;
  options.polish = !args.noPolish;
  const BulgeSolution s = solveBulge(*table, q, options);
  if (!s.ok()) return fail(cmd, s.message);
  Json j = {{"d", q.d},
            {"d_real", q.dReal},
            {"a", s.a},
            {"alpha", s.alpha},
            {"alpha_degrees", s.alpha * 180.0 / kPi},
            {"status", toString(s.status)},
            {"branch", toString(s.branch)},
            {"length", s.length},
            {"table_length", s.tableLength},
            {"scale", s.scale},
            {"polished", options.polish},
            {"evaluations", s.evaluations},
            {"converged", s.converged},
            {"grid", gridJson(*table)}};
  if (!s.message.empty()) j["message"] = s.message;
  if (args.json) {
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::cout << "a = " << num(s.a) << "  alpha = " << num(s.alpha) << " rad ("
            << num(s.alpha * 180.0 / kPi, 6) << " deg)\n"
            << "status " << toString(s.status) << ", branch " << toString(s.branch) << ", length "
            << num(s.length, 10) << " (target " << num(q.dReal, 10) << ", table "
            << num(s.tableLength, 10) << "), " << s.evaluations << " exact evaluations\n";
  if (!s.message.empty()) std::cout << "note: " << s.message << '\n';
  return kExitOk;
}

}  // namespace

void addBulgeCommand(CLI::App& app, CommandList& commands) {
  CLI::App* bulge = app.add_subcommand(
      "bulge", "Wrinkle bulge cross-section: arc length S(d, a, alpha) and its inverse (§5.1)");
  bulge->require_subcommand(1);

  auto length = std::make_shared<LengthArgs>();
  CLI::App* len = bulge->add_subcommand(
      "length", "Arc length of the Hermite segment, from the table and by direct integration");
  len->add_option("--d", length->d, "Chord length |P0P1| (mm)")->required();
  len->add_option("--a", length->a, "Tangent amplitude (mm)")->required();
  len->add_option("--alpha", length->alpha, "Tangent angle to the chord (radians)")->required();
  addFamilyOptions(len, length->family);
  len->add_flag("--json", length->json, "Print JSON");

  auto solve = std::make_shared<SolveArgs>();
  CLI::App* sol = bulge->add_subcommand(
      "solve", "Tangent amplitude and angle giving the target arc length d_real");
  sol->add_option("--d", solve->d, "Chord length |P0P1| (mm)")->required();
  CLI::Option* dreal = sol->add_option("--dreal", solve->dReal, "Target arc length (mm)");
  CLI::Option* dinit =
      sol->add_option("--dinit", solve->dInit, "Rest arc length; with --age, d_real by eq. 10");
  dreal->excludes(dinit);
  sol->add_option("--age", solve->age, "Age in years (with --dinit)");
  sol->add_option("--emphasis", solve->emphasis, "Wrinkle emphasis coefficient (default 1)");
  sol->add_option("--age0", solve->skin.age0, "AGE0, years (default 35)");
  sol->add_option("--age-max", solve->skin.ageMax, "AGE_MAX, years (default 90)");
  sol->add_option("--dil-max", solve->skin.dilMax, "DIL_MAX (default 0.15)");
  sol->add_option("--a", solve->a, "Current tangent amplitude (mm, default d)");
  sol->add_option("--alpha-min", solve->alphaMin, "Lowest tangent angle (radians, default 0)");
  sol->add_option("--alpha-max", solve->alphaMax,
                  "Steepest tangent angle (radians, default pi/2, at most pi)");
  addFamilyOptions(sol, solve->family);
  sol->add_flag("--no-polish", solve->noPolish,
                "Table inverse only (the paper's method), no refinement on the exact S");
  sol->add_flag("--json", solve->json, "Print JSON");

  commands.push_back({bulge, [bulge, len, sol, length, solve]() {
                        if (len->parsed()) return runLength(*length);
                        if (sol->parsed()) return runSolve(*solve);
                        return fail(bulge->get_name(), "expected length or solve", kExitUsage);
                      }});
}

}  // namespace mimic::app
