#include "mimic/mask/mask_io.h"

#include <cassert>
#include <cmath>

#include "mimic/util/atomic_file.h"
#include "mimic/util/json_reader.h"

namespace mimic {

// Defined in the generated embedded_reference_mask.cpp (see src/CMakeLists.txt).
extern const char* const kEmbeddedReferenceMask;

namespace {

using Json = nlohmann::json;

double unitScale(JsonReader& r, const std::string& units) {
  if (units == "mm") return 1.0;
  if (units == "cm") return 10.0;
  if (units == "m") return 1000.0;
  r.fail("/units", "must be \"mm\", \"cm\" or \"m\", not \"" + units + "\"");
  return 1.0;
}

void readGrid(JsonReader& r, const Json& root, double scale, ControlGrid* grid) {
  const Json* g = r.object(root, "", "grid");
  if (!g) return;
  const long long nu = r.integer(*g, "/grid", "nu", 0);
  const long long nv = r.integer(*g, "/grid", "nv", 0);
  const Json* pts = r.array(*g, "/grid", "points");
  if (!pts || !r.ok()) return;
  if (nu < 4 || nv < 4 || nu > 4096 || nv > 4096) {
    r.fail("/grid", "nu and nv must be integers in [4, 4096]");
    return;
  }
  if (pts->size() != size_t(nu * nv)) {
    r.fail("/grid/points",
           "has " + std::to_string(pts->size()) + " points, nu*nv is " + std::to_string(nu * nv));
    return;
  }
  *grid = ControlGrid(int(nu), int(nv));
  for (size_t k = 0; k < pts->size(); ++k) {
    double xyz[3];
    if (!r.vector((*pts)[k], JsonReader::path("/grid/points", k), 3, xyz)) return;
    grid->points[k] = glm::dvec3(xyz[0], xyz[1], xyz[2]) * scale;
  }
}

void readWrinkle(JsonReader& r, const Json& j, const std::string& at, double scale, Wrinkle* w) {
  w->id = r.string(j, at, "id", "");
  const std::string axis = r.string(j, at, "axis", "v");
  if (axis == "u")
    w->axis = IsoAxis::U;
  else if (axis == "v")
    w->axis = IsoAxis::V;
  else
    r.fail(JsonReader::path(at, "axis"), "must be \"u\" or \"v\"");
  w->line = int(r.integer(j, at, "line", 0));
  w->from = int(r.integer(j, at, "from", 0));
  w->to = int(r.integer(j, at, "to", 1));
  const std::string kind = r.string(j, at, "kind", "symmetric", false);
  if (auto k = bulgeKindFromString(kind))
    w->kind = *k;
  else
    r.fail(JsonReader::path(at, "kind"), "must be \"symmetric\" or \"asymmetric\"");
  if (const Json* acts = r.array(j, at, "actions", false)) {
    for (size_t k = 0; k < acts->size(); ++k) {
      if (!(*acts)[k].is_string())
        r.fail(JsonReader::path(JsonReader::path(at, "actions"), k), "must be a string");
      else
        w->actions.push_back((*acts)[k].get<std::string>());
    }
  }
  w->emphasis = r.number(j, at, "emphasis", 1.0, false);
  w->width = r.number(j, at, "width", 4.0, false) * scale;
}

void readPoints(JsonReader& r, const Json& root, WrinkleMask* mask) {
  const Json* pts = r.object(root, "", "points");
  if (!pts) return;
  for (auto it = pts->begin(); it != pts->end(); ++it) {
    double uv[2];
    if (r.vector(it.value(), JsonReader::path("/points", it.key()), 2, uv))
      mask->points.push_back({it.key(), glm::dvec2(uv[0], uv[1])});
  }
}

bool readUv(JsonReader& r, const Json& j, const std::string& at, const char* key, glm::dvec2* uv) {
  const auto it = j.find(key);
  if (it == j.end()) {
    r.fail(JsonReader::path(at, key), "is missing");
    return false;
  }
  double v[2];
  if (!r.vector(*it, JsonReader::path(at, key), 2, v)) return false;
  *uv = glm::dvec2(v[0], v[1]);
  return true;
}

void readZone(JsonReader& r, const Json& j, const std::string& at, MaskZone* z) {
  const Json* zone = r.object(j, at, "zone");
  if (!zone) return;
  const std::string zat = JsonReader::path(at, "zone");
  readUv(r, *zone, zat, "centre", &z->centre);
  readUv(r, *zone, zat, "radii", &z->radii);
  z->inner = r.number(*zone, zat, "inner", 0.0, false);
}

void readField(JsonReader& r, const Json& j, const std::string& at, ForceField* f) {
  if (!j.is_object()) {
    r.fail(at, "must be an object");
    return;
  }
  const std::string type = r.string(j, at, "type", "linear");
  if (auto t = forceTypeFromString(type))
    f->type = *t;
  else
    r.fail(JsonReader::path(at, "type"),
           "must be one of linear, sheet, sphincter, pucker, jaw, lid, line, pressure");
  readUv(r, j, at, "origin", &f->origin);
  readUv(r, j, at, "insertion", &f->insertion);
  readZone(r, j, at, &f->zone);
  f->strength = r.number(j, at, "strength", 0.0);
  f->param = r.number(j, at, "param", 0.0, false);
}

void readActions(JsonReader& r, const Json& root, WrinkleMask* mask) {
  const Json* acts = r.array(root, "", "actions", false);
  if (!acts) return;
  for (size_t k = 0; k < acts->size(); ++k) {
    const std::string at = JsonReader::path("/actions", k);
    const Json& j = (*acts)[k];
    if (!j.is_object()) {
      r.fail(at, "must be an object");
      continue;
    }
    FacialAction a;
    a.id = r.string(j, at, "id", "");
    a.muscle = r.string(j, at, "muscle", "");
    a.side = r.string(j, at, "side", "", false);
    a.facs = r.string(j, at, "facs", "", false);
    if (const Json* fs = r.array(j, at, "fields")) {
      a.fields.resize(fs->size());
      for (size_t f = 0; f < fs->size(); ++f)
        readField(r, (*fs)[f], JsonReader::path(JsonReader::path(at, "fields"), f), &a.fields[f]);
    }
    mask->actions.push_back(std::move(a));
  }
}

void readSkin(JsonReader& r, const Json& root, WrinkleMask* mask) {
  const Json* zones = r.array(root, "", "skin", false);
  if (!zones) return;
  for (size_t k = 0; k < zones->size(); ++k) {
    const std::string at = JsonReader::path("/skin", k);
    const Json& j = (*zones)[k];
    if (!j.is_object()) {
      r.fail(at, "must be an object");
      continue;
    }
    SkinZone z;
    z.id = r.string(j, at, "id", "");
    readZone(r, j, at, &z.zone);
    z.stiffness = r.number(j, at, "stiffness", 1.0);
    mask->skin.push_back(std::move(z));
  }
}

void readExpressions(JsonReader& r, const Json& root, WrinkleMask* mask) {
  const Json* exprs = r.object(root, "", "expressions", false);
  if (!exprs) return;
  for (auto it = exprs->begin(); it != exprs->end(); ++it) {
    const std::string at = JsonReader::path("/expressions", it.key());
    if (!it.value().is_object()) {
      r.fail(at, "must be an object of action amplitudes");
      continue;
    }
    Expression e{it.key(), {}};
    for (auto a = it.value().begin(); a != it.value().end(); ++a)
      e.amplitudes.emplace_back(a.key(), r.number(it.value(), at, a.key().c_str(), 0.0));
    mask->expressions.push_back(std::move(e));
  }
}

Json uvJson(glm::dvec2 uv) {
  return Json::array({uv.x, uv.y});
}

Json zoneJson(const MaskZone& z) {
  return {{"centre", uvJson(z.centre)}, {"radii", uvJson(z.radii)}, {"inner", z.inner}};
}

Json actionsJson(const WrinkleMask& mask) {
  Json acts = Json::array();
  for (const FacialAction& a : mask.actions) {
    Json fields = Json::array();
    for (const ForceField& f : a.fields)
      fields.push_back({{"type", toString(f.type)},
                        {"origin", uvJson(f.origin)},
                        {"insertion", uvJson(f.insertion)},
                        {"zone", zoneJson(f.zone)},
                        {"strength", f.strength},
                        {"param", f.param}});
    acts.push_back({{"id", a.id},
                    {"muscle", a.muscle},
                    {"side", a.side},
                    {"facs", a.facs},
                    {"fields", std::move(fields)}});
  }
  return acts;
}

}  // namespace

Expected<WrinkleMask> parseMask(const std::string& text, const std::string& sourceName) {
  JsonReader r(sourceName);
  Expected<Json> parsed = r.parse(text);
  if (!parsed) return parsed.error();
  const Json& root = *parsed;
  if (!root.is_object()) return Error{sourceName + ": the top level must be a JSON object"};
  if (Status st =
          r.checkFormat(root, "mimic-wrinkle-mask", kMaskFormatVersion, "a Mimic wrinkle mask");
      !st)
    return st.error();
  WrinkleMask mask;
  mask.name = r.string(root, "", "name", "mask", false);
  const double scale = unitScale(r, r.string(root, "", "units", "mm", false));
  mask.tension = r.number(root, "", "tension", 0.5, false);
  readGrid(r, root, scale, &mask.grid);
  if (const Json* ws = r.array(root, "", "wrinkles", false)) {
    for (size_t k = 0; k < ws->size(); ++k) {
      Wrinkle w;
      readWrinkle(r, (*ws)[k], JsonReader::path("/wrinkles", k), scale, &w);
      mask.wrinkles.push_back(std::move(w));
    }
  }
  readPoints(r, root, &mask);
  readActions(r, root, &mask);
  readSkin(r, root, &mask);
  readExpressions(r, root, &mask);
  if (!r.ok()) return r.summary();
  if (Status st = validateMask(mask); !st) return withContext(st.error(), sourceName);
  return mask;
}

Expected<WrinkleMask> loadMask(const std::filesystem::path& path) {
  Expected<std::string> text = readFile(path);
  if (!text) return text.error();
  return parseMask(*text, path.string());
}

std::string serializeMask(const WrinkleMask& mask) {
  Json root;
  root["format"] = "mimic-wrinkle-mask";
  root["version"] = kMaskFormatVersion;
  root["name"] = mask.name;
  root["units"] = "mm";
  root["tension"] = mask.tension;
  Json pts = Json::array();
  for (const glm::dvec3& p : mask.grid.points) pts.push_back({p.x, p.y, p.z});
  root["grid"] = {{"nu", mask.grid.nu}, {"nv", mask.grid.nv}, {"points", std::move(pts)}};
  Json ws = Json::array();
  for (const Wrinkle& w : mask.wrinkles) {
    ws.push_back({{"id", w.id},
                  {"axis", w.axis == IsoAxis::U ? "u" : "v"},
                  {"line", w.line},
                  {"from", w.from},
                  {"to", w.to},
                  {"kind", toString(w.kind)},
                  {"actions", w.actions},
                  {"emphasis", w.emphasis},
                  {"width", w.width}});
  }
  root["wrinkles"] = std::move(ws);
  Json cps = Json::object();
  for (const CharacteristicPoint& p : mask.points) cps[p.id] = {p.uv.x, p.uv.y};
  root["points"] = std::move(cps);
  if (!mask.actions.empty()) root["actions"] = actionsJson(mask);
  if (!mask.skin.empty()) {
    Json zones = Json::array();
    for (const SkinZone& z : mask.skin)
      zones.push_back({{"id", z.id}, {"zone", zoneJson(z.zone)}, {"stiffness", z.stiffness}});
    root["skin"] = std::move(zones);
  }
  if (!mask.expressions.empty()) {
    Json exprs = Json::object();
    for (const Expression& e : mask.expressions) {
      Json amps = Json::object();
      for (const auto& [action, amount] : e.amplitudes) amps[action] = amount;
      exprs[e.id] = std::move(amps);
    }
    root["expressions"] = std::move(exprs);
  }
  return root.dump(1) + "\n";
}

Status saveMask(const std::filesystem::path& path, const WrinkleMask& mask) {
  if (Status st = validateMask(mask); !st) return withContext(st.error(), path.string());
  return writeFileAtomically(path, serializeMask(mask));
}

const WrinkleMask& referenceMask() {
  // The embedded file is checked by the tests; failing to parse it is a build defect.
  static const WrinkleMask mask = [] {
    Expected<WrinkleMask> m = parseMask(kEmbeddedReferenceMask, "built-in reference mask");
    assert(m.ok());
    return m.ok() ? std::move(m).value() : WrinkleMask{};
  }();
  return mask;
}

}  // namespace mimic
