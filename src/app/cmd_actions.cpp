// mimic actions [--mask MASK] [--json]: the facial actions a mask defines (muscle, side, FACS
// unit, force types) and its expression presets.
#include <iomanip>
#include <iostream>
#include <set>

#include <nlohmann/json.hpp>

#include "command.h"
#include "face_source.h"

namespace mimic::app {
namespace {

struct ActionsOpts {
  std::string mask;
  bool json = false;
};

std::string fieldTypes(const FacialAction& a) {
  std::string out;
  std::set<std::string> seen;
  for (const ForceField& f : a.fields)
    if (seen.insert(toString(f.type)).second)
      out += (out.empty() ? "" : "+") + std::string(toString(f.type));
  return out;
}

int runActions(const ActionsOpts& o) {
  Expected<WrinkleMask> mask = loadMaskOrDefault(o.mask);
  if (!mask) return fail("actions", mask.error().message);
  if (mask->actions.empty())
    return fail("actions", (o.mask.empty() ? std::string("the built-in mask") : o.mask) +
                               " defines no facial actions");
  if (o.json) {
    nlohmann::json acts = nlohmann::json::array();
    for (const FacialAction& a : mask->actions)
      acts.push_back({{"id", a.id},
                      {"muscle", a.muscle},
                      {"side", a.side},
                      {"facs", a.facs},
                      {"type", fieldTypes(a)},
                      {"fields", a.fields.size()}});
    nlohmann::json exprs = nlohmann::json::object();
    for (const Expression& e : mask->expressions) {
      nlohmann::json amps = nlohmann::json::object();
      for (const auto& [id, v] : e.amplitudes) amps[id] = v;
      exprs[e.id] = std::move(amps);
    }
    std::cout
        << nlohmann::json{{"actions", std::move(acts)}, {"expressions", std::move(exprs)}}.dump(2)
        << '\n';
    return kExitOk;
  }
  std::cout << std::left << std::setw(32) << "action" << std::setw(24) << "muscle" << std::setw(6)
            << "side" << std::setw(7) << "FACS"
            << "force\n";
  for (const FacialAction& a : mask->actions)
    std::cout << std::setw(32) << a.id << std::setw(24) << a.muscle << std::setw(6)
              << (a.side.empty() ? "-" : a.side) << std::setw(7) << (a.facs.empty() ? "-" : a.facs)
              << fieldTypes(a) << '\n';
  std::cout << mask->actions.size() << " actions; expressions:";
  for (const Expression& e : mask->expressions) std::cout << ' ' << e.id;
  std::cout << '\n';
  return kExitOk;
}

}  // namespace

void addActionsCommand(CLI::App& app, CommandList& commands) {
  auto o = std::make_shared<ActionsOpts>();
  CLI::App* sub = app.add_subcommand("actions", "List the facial actions and expression presets");
  sub->add_option("--mask", o->mask, "wrinkle mask JSON (default: the built-in reference mask)");
  sub->add_flag("--json", o->json, "print JSON");
  commands.push_back({sub, [o] { return runActions(*o); }});
}

}  // namespace mimic::app
