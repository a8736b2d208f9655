// mimic fit-cylinder MESH [--init ox,oy,oz,dx,dy,dz,r] [--energy paper|normalized]
//                         [--fixed auto|x|y|z] [--max-iterations N] [--json]:
// fits the projection cylinder of paper §3.1 to a mesh's vertices and prints it.
//
// Exit codes: 0 a usable cylinder; 1 an unreadable mesh, a bad --init, degenerate points, or a
// fit that is not usable (bad start, nonsensical radius: the result is still printed, then the
// reason on stderr); 2 usage errors.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "command.h"
#include "mimic/geometry/cylinder_fit.h"
#include "mimic/io/mesh_io.h"

namespace mimic::app {
namespace {

using Json = nlohmann::json;
constexpr const char* kName = "fit-cylinder";

// "ox,oy,oz,dx,dy,dz,r" -> Cylinder, or an error naming the bad field.
Expected<Cylinder> parseInit(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string field;
  while (std::getline(in, field, ',')) {
    const char* begin = field.c_str();
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(begin, &end);
    while (end && *end == ' ') ++end;
    if (field.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(x))
      return Error{"--init: '" + field + "' is not a finite number"};
    v.push_back(x);
  }
  if (!text.empty() && text.back() == ',') return Error{"--init: trailing comma"};
  if (v.size() != 7)
    return Error{"--init: expected 7 comma-separated numbers ox,oy,oz,dx,dy,dz,r, got " +
                 std::to_string(v.size())};
  Cylinder c{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6]};
  if (Status st = checkCylinder(c, "--init"); !st) return st.error();
  return c;
}

Json vec(const glm::dvec3& v) {
  return Json::array({v.x, v.y, v.z});
}

Json toJson(const std::string& mesh, const CylinderFitSummary& s) {
  return {{"mesh", mesh},
          {"points", s.pointCount},
          {"energy", toString(s.energy)},
          {"origin", vec(s.cylinder.origin)},
          {"axis", vec(s.cylinder.axis)},
          {"radius", s.cylinder.radius},
          {"rms_residual", s.rmsRadialResidual},
          {"max_residual", s.maxRadialResidual},
          {"arc_deg", s.arcDeg},
          {"termination", s.termination},
          {"message", s.message},
          {"iterations", s.iterations},
          {"initial_energy", s.initialEnergy},
          {"final_energy", s.finalEnergy},
          {"initial",
           {{"origin", vec(s.initial.origin)},
            {"axis", vec(s.initial.axis)},
            {"radius", s.initial.radius}}},
          {"fixed_coordinate", std::string(1, "xyz"[s.fixedCoordinate])},
          {"axis_turn_deg", s.axisTurnDeg},
          {"usable", s.usable},
          {"bad_start", s.badStart},
          {"warnings", s.warnings}};
}

std::string fmt(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string fmt(const glm::dvec3& v) {
  return "(" + fmt(v.x) + ", " + fmt(v.y) + ", " + fmt(v.z) + ")";
}

void printText(const std::string& mesh, const CylinderFitSummary& s) {
  std::cout << mesh << ": cylinder fit, " << toString(s.energy) << " energy, " << s.pointCount
            << " points\n"
            << "  origin: " << fmt(s.cylinder.origin) << " mm\n"
            << "  axis: " << fmt(s.cylinder.axis) << "\n"
            << "  radius: " << fmt(s.cylinder.radius) << " mm\n"
            << "  residual: rms " << fmt(s.rmsRadialResidual) << " mm, max "
            << fmt(s.maxRadialResidual) << " mm\n"
            << "  arc: " << fmt(s.arcDeg) << " deg\n"
            << "  termination: " << s.termination << " after " << s.iterations << " iterations ("
            << s.message << ")\n"
            << "  energy: " << fmt(s.initialEnergy) << " -> " << fmt(s.finalEnergy) << "\n";
  for (const std::string& w : s.warnings) std::cout << "  warning: " << w << "\n";
}

}  // namespace

void addFitCylinderCommand(CLI::App& app, CommandList& commands) {
  struct Opts {
    std::string mesh;
    std::string init;
    std::string energy = "paper";
    std::string fixed = "auto";
    int maxIterations = 200;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub =
      app.add_subcommand(kName, "Fit the projection cylinder (paper §3.1) to a mesh's vertices");
  sub->add_option("MESH", o->mesh, "mesh file (OBJ, PLY, OFF, STL, glTF)")->required();
  sub->add_option(
      "--init", o->init,
      "initial cylinder ox,oy,oz,dx,dy,dz,r in mm (write --init=-1,... for a leading minus); "
      "default: estimated from the points");
  sub->add_option("--energy", o->energy, "paper (eq. 1) or normalized (squared distances)")
      ->check(CLI::IsMember({"paper", "normalized"}));
  sub->add_option("--fixed", o->fixed,
                  "coordinate of the axis held fixed (paper §3.1): auto (largest of the start), "
                  "x, y or z")
      ->check(CLI::IsMember({"auto", "x", "y", "z"}));
  sub->add_option("--max-iterations", o->maxIterations, "solver iterations")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--json", o->json, "print JSON");
  commands.push_back({sub, [o]() -> int {
                        CylinderFitOptions options;
                        Expected<CylinderEnergy> energy = parseCylinderEnergy(o->energy);
                        if (!energy) return fail(kName, energy.error().message, kExitUsage);
                        options.energy = *energy;
                        options.maxIterations = o->maxIterations;
                        options.fixedCoordinate = o->fixed == "x"   ? FixedCoordinate::X
                                                  : o->fixed == "y" ? FixedCoordinate::Y
                                                  : o->fixed == "z" ? FixedCoordinate::Z
                                                                    : FixedCoordinate::Auto;

                        std::optional<Cylinder> start;
                        if (!o->init.empty()) {
                          Expected<Cylinder> c = parseInit(o->init);
                          if (!c) return fail(kName, c.error().message);
                          start = *c;
                        }
                        MeshReadOptions ro;
                        ro.requireManifold = false;  // only the vertices matter
                        Expected<TriMesh> mesh = readMesh(o->mesh, ro);
                        if (!mesh) return fail(kName, mesh.error().message);

                        Expected<CylinderFitSummary> fit =
                            start ? fitCylinder(mesh->positions, *start, options)
                                  : fitCylinder(mesh->positions, options);
                        if (!fit) return fail(kName, o->mesh + ": " + fit.error().message);
                        if (o->json)
                          std::cout << toJson(o->mesh, *fit).dump(2) << "\n";
                        else
                          printText(o->mesh, *fit);
                        if (!fit->usable)
                          return fail(kName, o->mesh + ": the fit is not usable: " +
                                                 (fit->warnings.empty() ? std::string("unknown")
                                                                        : fit->warnings[0]));
                        return kExitOk;
                      }});
}

}  // namespace mimic::app
