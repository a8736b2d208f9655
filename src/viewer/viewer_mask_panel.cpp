// The viewer's mask editor: the Mask panel, control-point picking and dragging in the viewport,
// the rig rebuilt after each mask edit, and the mask overlays (control grid, muscles, forces,
// fitted cylinder). Geometry is in viewer_mask.cpp.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include <imgui.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_edit.h"
#include "mimic/viewer/viewer.h"
#include "mimic/viewer/viewer_transfer.h"
#include "viewer_ui.h"

namespace mimic {

namespace {

constexpr ImGuiWindowFlags kMaskPanelFlags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                             ImGuiWindowFlags_NoCollapse |
                                             ImGuiWindowFlags_NoSavedSettings;
constexpr size_t kCylinderFitPoints = 4000;
const glm::vec3 kHandleColour{0.3f, 0.9f, 1.0f};
const glm::vec3 kGridColour{0.25f, 0.7f, 0.85f};

const char* axisName(IsoAxis a) {
  return a == IsoAxis::U ? "u" : "v";
}

// The rest face's BVH, rebuilt once per rig (mask revision): what control points slide over.
const TriangleBvh* restSurface(MaskEditorState& me, const MaskMesh& rest) {
  if (me.surfaceRevision != me.builtMaskRevision || !me.surface) {
    me.surfaceRevision = me.builtMaskRevision;
    Expected<TriangleBvh> bvh = TriangleBvh::build(rest.mesh);
    me.surface.reset();
    if (bvh) me.surface = std::move(*bvh);
  }
  return me.surface ? &*me.surface : nullptr;
}

}  // namespace

void Viewer::setMaskEditing(bool on) {
  maskEditor_.editing = on;
  if (!on) {
    maskEditor_.dragging = false;
    maskEditor_.pointI = maskEditor_.pointJ = -1;
  }
}

Status Viewer::selectControlPoint(int i, int j) {
  if (i == -1 && j == -1) {
    maskEditor_.pointI = maskEditor_.pointJ = -1;
    return {};
  }
  const ControlGrid& g = document_.mask().grid;
  if (i < 0 || j < 0 || i >= g.nu || j >= g.nv)
    return Error{"control point (" + std::to_string(i) + ", " + std::to_string(j) +
                 ") is outside the " + std::to_string(g.nu) + "x" + std::to_string(g.nv) +
                 " grid (i in 0.." + std::to_string(g.nu - 1) + ", j in 0.." +
                 std::to_string(g.nv - 1) + ")"};
  maskEditor_.pointI = i;
  maskEditor_.pointJ = j;
  return {};
}

Status Viewer::moveControlPoint(int i, int j, const glm::dvec3& to) {
  if (Status st = selectControlPoint(i, j); !st) return st;
  return document_.editMask(mimic::moveControlPoint(i, j, to));
}

Camera Viewer::viewportCamera() const {
  const Aabb box = viewBox();
  return camera_.toCamera(0.5f * glm::length(box.size()) +
                          glm::length(camera_.target - box.center()));
}

glm::vec3 Viewer::poseDisplacementOfControl(int i, int j) const {
  return poseDisplacementAt(rig_->restMesh(), mesh_.positions,
                            controlPointUv(document_.mask(), i, j));
}

Status Viewer::dragControlPointTo(int i, int j, float x, float y) {
  if (Status st = selectControlPoint(i, j); !st) return st;
  // The handle is drawn where the pose carries it: drag the rest point in a camera shifted back.
  const Camera cam = shiftedCamera(viewportCamera(), -poseDisplacementOfControl(i, j));
  const glm::dvec3 start = document_.mask().grid.at(i, j);
  const std::optional<glm::vec3> from =
      projectToPixel(cam, layout_.viewportWidth, layout_.viewportHeight, glm::vec3(start));
  if (!from)
    return Error{"control point (" + std::to_string(i) + ", " + std::to_string(j) +
                 ") is not in view"};
  const glm::vec2 to(x - float(layout_.viewportX), y - float(layout_.viewportY));
  const TriangleBvh* surface = restSurface(maskEditor_, rig_->restMesh());
  if (!surface)
    return moveControlPoint(i, j,
                            dragInViewPlane(cam, layout_.viewportWidth, layout_.viewportHeight,
                                            start, glm::vec2(*from), to));
  const TriMesh& rest = rig_->restMesh().mesh;
  return moveControlPoint(
      i, j,
      dragOverSurface(cam, layout_.viewportWidth, layout_.viewportHeight, rest, *surface, start,
                      surfaceOffset(rest, *surface, start), glm::vec2(*from), to)
          .position);
}

std::vector<ControlHandle> Viewer::visibleHandles() const {
  const MaskEditorState& me = maskEditor_;
  if (!me.editing) return {};
  const WrinkleMask& mask = document_.mask();
  std::vector<ControlHandle> handles;
  if (me.pointI >= 0) handles = controlRegionAround(mask, me.pointI, me.pointJ);
  if (selectedWrinkle_ >= 0) {
    std::vector<ControlHandle> more = controlRegionOfWrinkle(mask, selectedWrinkle_);
    for (const ControlHandle& h : more)
      if (std::none_of(handles.begin(), handles.end(),
                       [&](const ControlHandle& x) { return x.i == h.i && x.j == h.j; }))
        handles.push_back(h);
  }
  // Nothing selected: the whole grid, so there is something to grab.
  if (handles.empty())
    for (int j = 0; j < mask.grid.nv; ++j)
      for (int i = 0; i < mask.grid.nu; ++i)
        handles.push_back({i, j, glm::vec3(mask.grid.at(i, j))});
  poseHandles(mask, rig_->restMesh(), mesh_.positions, handles);
  if (me.dragging)
    for (ControlHandle& h : handles)
      if (h.i == me.pointI && h.j == me.pointJ)
        h.position = glm::vec3(me.dragPosition) + me.dragDisplacement;
  return handles;
}

MaskPick Viewer::pickAt(float x, float y) const {
  const MaskMesh& rest = rig_->restMesh();
  std::vector<std::vector<glm::vec3>> lines;
  for (const WrinkleVertices& w : rest.wrinkles) {
    std::vector<glm::vec3> line;
    for (uint32_t v : w.vertices) line.push_back(mesh_.positions[v]);
    lines.push_back(std::move(line));
  }
  return pickMaskElement(viewportCamera(), layout_.viewportWidth, layout_.viewportHeight,
                         {x - float(layout_.viewportX), y - float(layout_.viewportY)}, lines,
                         visibleHandles(), kPickRadiusPixels);
}

bool Viewer::handleMaskDrag(bool pressInside) {
  MaskEditorState& me = maskEditor_;
  const ImGuiIO& io = ImGui::GetIO();
  const glm::vec2 mouse(io.MousePos.x, io.MousePos.y);
  if (me.dragging) {
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      const glm::vec2 origin(float(layout_.viewportX), float(layout_.viewportY));
      const Camera cam = shiftedCamera(viewportCamera(), -me.dragDisplacement);
      const TriangleBvh* surface = restSurface(me, rig_->restMesh());
      // A press that has not moved edits nothing (the surface under the handle is float).
      me.dragPosition =
          mouse == me.dragPixel ? me.dragStart
          : surface
              ? dragOverSurface(cam, layout_.viewportWidth, layout_.viewportHeight,
                                rig_->restMesh().mesh, *surface, me.dragStart, me.dragOffset,
                                me.dragPixel - me.dragGrab - origin, mouse - me.dragGrab - origin)
                    .position
              : dragInViewPlane(cam, layout_.viewportWidth, layout_.viewportHeight, me.dragStart,
                                me.dragPixel, mouse);
      return true;
    }
    me.dragging = false;
    if (me.dragPosition != me.dragStart)
      report(document_.editMask(mimic::moveControlPoint(me.pointI, me.pointJ, me.dragPosition)));
    return true;
  }
  if (!me.editing || !pressInside || io.KeyShift || transfer_->placing() ||
      !ImGui::IsMouseClicked(ImGuiMouseButton_Left))
    return false;
  const MaskPick pick = pickAt(mouse.x, mouse.y);
  if (pick.kind != MaskPick::Kind::ControlPoint) return false;
  report(selectControlPoint(pick.i, pick.j));
  me.dragging = true;
  me.dragStart = me.dragPosition = document_.mask().grid.at(pick.i, pick.j);
  me.dragPixel = mouse;
  me.dragDisplacement = poseDisplacementOfControl(pick.i, pick.j);
  // The handle keeps its place relative to the cursor (a press within the pick radius).
  const glm::vec2 origin(float(layout_.viewportX), float(layout_.viewportY));
  const std::optional<glm::vec3> handle =
      projectToPixel(viewportCamera(), layout_.viewportWidth, layout_.viewportHeight,
                     glm::vec3(me.dragStart) + me.dragDisplacement);
  me.dragGrab = handle ? mouse - origin - glm::vec2(*handle) : glm::vec2(0.0f);
  const TriangleBvh* surface = restSurface(me, rig_->restMesh());
  me.dragOffset = surface ? surfaceOffset(rig_->restMesh().mesh, *surface, me.dragStart) : 0.0;
  return true;
}

void Viewer::syncMaskRig() {
  if (document_.maskRevision() == maskEditor_.builtMaskRevision) return;
  if (Status st = rebuildFace(true); !st) {
    // The face cannot be built from the edited mask: take the edit back, keep the old face.
    document_.undo();
    maskEditor_.builtMaskRevision = document_.maskRevision();
    setStatus("mask edit undone: " + st.error().message, true);
  }
}

const std::optional<CylinderFitSummary>& Viewer::fittedCylinder() {
  MaskEditorState& me = maskEditor_;
  if (me.cylinderRevision == me.builtMaskRevision) return me.cylinder;
  me.cylinderRevision = me.builtMaskRevision;
  me.cylinder.reset();
  me.cylinderError.clear();
  const std::vector<glm::vec3>& all = rig_->restMesh().mesh.positions;
  const size_t step = std::max<size_t>(1, all.size() / kCylinderFitPoints);
  std::vector<glm::vec3> points;
  for (size_t k = 0; k < all.size(); k += step) points.push_back(all[k]);
  Expected<CylinderFitSummary> fit = fitCylinder(points);
  if (!fit) {
    me.cylinderError = fit.error().message;
  } else if (!fit->usable) {
    me.cylinderError = fit->warnings.empty() ? "the fit is unusable" : fit->warnings.front();
  } else {
    me.cylinder = std::move(*fit);
  }
  if (!me.cylinderError.empty()) setStatus("cylinder fit: " + me.cylinderError, true);
  return me.cylinder;
}

void Viewer::addMaskOverlays(RenderScene& scene) {
  if (transfer_->placing()) return;  // the viewport shows the face being landmarked
  const MaskMesh& rest = rig_->restMesh();
  if (overlays_.muscles) addMuscleAttachments(rest, mesh_.positions, rig_->mask(), scene);
  if (overlays_.forces) {
    std::vector<glm::vec3> forces;
    rig_->muscles().forces(document_.pose().amplitudes, forces);
    addForceArrows(rest, mesh_.positions, forces, scene);
  }
  if (overlays_.cylinder)
    if (const std::optional<CylinderFitSummary>& c = fittedCylinder())
      addCylinderWire(c->cylinder, rest.mesh.positions, scene);
  const MaskEditorState& me = maskEditor_;
  if (!me.editing) return;
  const std::vector<ControlHandle> handles = visibleHandles();
  const bool whole = handles.size() == document_.mask().grid.points.size();
  // The grid lines between neighbouring handles of the region.
  auto find = [&](int i, int j) -> const ControlHandle* {
    for (const ControlHandle& h : handles)
      if (h.i == i && h.j == j) return &h;
    return nullptr;
  };
  for (const ControlHandle& h : handles) {
    for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{0, 1}})
      if (const ControlHandle* n = find(h.i + di, h.j + dj))
        scene.lines.push_back({{h.position, n->position}, kGridColour, whole ? 0.8f : 1.2f});
    const bool selected = h.i == me.pointI && h.j == me.pointJ;
    scene.markers.push_back({h.position, selected ? glm::vec3(1.0f) : kHandleColour,
                             selected ? 7.0f : (whole ? 2.5f : 4.0f), true});
  }
  // While dragging: the isolines of the mask as it will be (a cheap preview; the face follows
  // on release).
  if (me.dragging) {
    WrinkleMask preview = document_.mask();
    preview.grid.at(me.pointI, me.pointJ) = me.dragPosition;
    const std::vector<std::vector<glm::vec3>> lines =
        maskWrinkleLines(preview, rest, mesh_.positions);
    for (size_t w = 0; w < lines.size(); ++w)
      scene.lines.push_back({lines[w], glm::vec3(1.0f, 1.0f, 0.6f), 2.0f, false, true});
  }
}

float Viewer::maskPanelHeight() const {
  return std::floor(0.5f * float(layout_.viewportHeight));
}

void Viewer::drawMaskPanel() {
  MaskEditorState& me = maskEditor_;
  const float height = maskPanelHeight();
  ImGui::SetNextWindowPos(ImVec2(float(layout_.viewportX + layout_.viewportWidth),
                                 layout_.menuHeight + float(layout_.viewportHeight) - height),
                          ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(layout_.rightWidth, height), ImGuiCond_Always);
  ImGui::Begin("Mask", nullptr, kMaskPanelFlags);
  const WrinkleMask& mask = document_.mask();
  bool editing = me.editing;
  if (ImGui::Checkbox("Edit control points", &editing)) setMaskEditing(editing);
  ImGui::SameLine();
  ImGui::TextDisabled("%dx%d", mask.grid.nu, mask.grid.nv);
  if (ImGui::Button("Undo")) document_.undo();
  ImGui::SameLine();
  if (ImGui::Button("Redo")) document_.redo();
  if (document_.maskEdited()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.4f, 1.0f), "edited");
  }
  if (me.pointI >= 0) {
    glm::dvec3 p = mask.grid.at(me.pointI, me.pointJ);
    ImGui::Text("control point (%d, %d)", me.pointI, me.pointJ);
    ImGui::SetNextItemWidth(-1.0f);
    if (ImGui::InputScalarN("##xyz", ImGuiDataType_Double, &p.x, 3, nullptr, nullptr, "%.2f",
                            ImGuiInputTextFlags_EnterReturnsTrue))
      report(moveControlPoint(me.pointI, me.pointJ, p));
  }
  ImGui::Separator();
  // The wrinkle list.
  ImGui::BeginChild("##maskwrinkles", ImVec2(0.0f, 0.3f * height), true);
  for (size_t w = 0; w < mask.wrinkles.size(); ++w) {
    const Wrinkle& wr = mask.wrinkles[w];
    ImGui::PushID(int(w));
    const glm::vec3 c = paletteColor(w);
    ImGui::ColorButton("##c", ImVec4(c.x, c.y, c.z, 1.0f), ImGuiColorEditFlags_NoTooltip,
                       ImVec2(10, 10));
    ImGui::SameLine();
    char label[200];
    std::snprintf(label, sizeof label, "%s  %s=%d %d..%d", wr.id.c_str(), axisName(wr.axis),
                  wr.line, wr.from, wr.to);
    if (ImGui::Selectable(label, int(w) == selectedWrinkle_))
      selectWrinkle(int(w) == selectedWrinkle_ ? -1 : int(w));
    ImGui::PopID();
  }
  ImGui::EndChild();
  if (selectedWrinkle_ >= 0) {
    const Wrinkle& wr = mask.wrinkles[size_t(selectedWrinkle_)];
    const std::string id = wr.id;
    if (me.renameFor != selectedWrinkle_) {
      std::snprintf(me.renameBuffer, sizeof me.renameBuffer, "%s", id.c_str());
      me.renameFor = selectedWrinkle_;
    }
    ImGui::SetNextItemWidth(-70.0f);
    const bool enter = ImGui::InputText("##rename", me.renameBuffer, sizeof me.renameBuffer,
                                        ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if ((ImGui::Button("Rename") || enter) && id != me.renameBuffer)
      report(document_.editMask(renameWrinkle(id, me.renameBuffer)));
    double e = me.emphasisActive ? me.emphasisEdit : wr.emphasis;
    const double lo = 0.0, hi = 3.0;
    ImGui::SetNextItemWidth(-70.0f);
    if (ImGui::SliderScalar("##base", ImGuiDataType_Double, &e, &lo, &hi, "emphasis %.2f"))
      me.emphasisEdit = e;
    if (ImGui::IsItemActivated()) {
      me.emphasisActive = true;
      me.emphasisEdit = wr.emphasis;
    }
    // One undo entry per drag: the mask's emphasis is set when the slider is let go.
    if (ImGui::IsItemDeactivated()) {
      me.emphasisActive = false;
      if (me.emphasisEdit != wr.emphasis)
        report(document_.editMask(setWrinkleEmphasis(id, me.emphasisEdit)));
    }
    ImGui::SameLine();
    if (ImGui::Button("Delete")) {
      report(document_.editMask(deleteWrinkle(id)));
      selectWrinkle(-1);
    }
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Add a wrinkle on a knot line");
  ImGui::SetNextItemWidth(-1.0f);
  ImGui::InputText("##newid", me.newId, sizeof me.newId);
  const char* axes[] = {"u", "v"};
  const char* kinds[] = {"symmetric", "asymmetric"};
  ImGui::SetNextItemWidth(50.0f);
  ImGui::Combo("##axis", &me.newAxis, axes, 2);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-1.0f);
  ImGui::Combo("##kind", &me.newKind, kinds, 2);
  ImGui::PushItemWidth(55.0f);
  ImGui::InputInt("line", &me.newLine, 0);
  ImGui::SameLine();
  ImGui::InputInt("from", &me.newFrom, 0);
  ImGui::SameLine();
  ImGui::InputInt("to", &me.newTo, 0);
  ImGui::PopItemWidth();
  if (me.pointI >= 0 && ImGui::Button("From point")) {
    // The knot line through the selected control point (control index k + 1 is knot k).
    me.newLine = (me.newAxis == 1 ? me.pointJ : me.pointI) - 1;
    const int along = (me.newAxis == 1 ? me.pointI : me.pointJ) - 1;
    me.newFrom = std::max(0, along - 2);
    me.newTo = along + 2;
  }
  if (me.pointI >= 0) ImGui::SameLine();
  if (ImGui::Button("Add wrinkle")) {
    Wrinkle w;
    w.id = me.newId;
    w.axis = me.newAxis == 0 ? IsoAxis::U : IsoAxis::V;
    w.line = me.newLine;
    w.from = me.newFrom;
    w.to = me.newTo;
    w.kind = me.newKind == 0 ? BulgeKind::Symmetric : BulgeKind::Asymmetric;
    const Status st = document_.editMask(addWrinkle(w));
    report(st);
    if (st) selectWrinkle(int(document_.mask().wrinkles.size()) - 1);
  }
  ImGui::SetNextItemWidth(50.0f);
  ImGui::Combo("##knotaxis", &me.knotAxis, axes, 2);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70.0f);
  ImGui::InputDouble("##at", &me.knotAt, 0.0, 0.0, "%.2f");
  ImGui::SameLine();
  if (ImGui::Button("Insert knot line"))
    report(
        document_.editMask(insertKnotLine(me.knotAxis == 0 ? IsoAxis::U : IsoAxis::V, me.knotAt)));
  ImGui::End();
}

}  // namespace mimic
