#include "mimic/mask/mask_edit.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace mimic {

namespace {

class MoveControlPoint : public MaskCommand {
 public:
  MoveControlPoint(int i, int j, glm::dvec3 p) : i_(i), j_(j), to_(p) {}
  Status apply(WrinkleMask& m) override {
    if (i_ < 0 || j_ < 0 || i_ >= m.grid.nu || j_ >= m.grid.nv)
      return Error{"control point (" + std::to_string(i_) + ", " + std::to_string(j_) +
                   ") is outside the " + std::to_string(m.grid.nu) + "x" +
                   std::to_string(m.grid.nv) + " grid"};
    if (!std::isfinite(to_.x) || !std::isfinite(to_.y) || !std::isfinite(to_.z))
      return Error{"a control point cannot move to a non-finite position"};
    from_ = m.grid.at(i_, j_);
    m.grid.at(i_, j_) = to_;
    return {};
  }
  void revert(WrinkleMask& m) override { m.grid.at(i_, j_) = from_; }
  std::string label() const override { return "Move control point"; }

 private:
  int i_, j_;
  glm::dvec3 to_, from_{0.0};
};

// Knot insertion changes the grid size and re-indexes everything, so the simplest exact undo
// is to keep the previous mask.
class InsertKnotLine : public MaskCommand {
 public:
  InsertKnotLine(IsoAxis axis, double at) : axis_(axis), at_(at) {}
  Status apply(WrinkleMask& m) override {
    WrinkleMask before = m;
    Expected<int> line = insertKnotLineInPlace(m, axis_, at_);
    if (!line) return line.error();
    before_ = std::move(before);
    return {};
  }
  void revert(WrinkleMask& m) override { m = before_; }
  std::string label() const override { return "Insert knot line"; }

 private:
  IsoAxis axis_;
  double at_;
  WrinkleMask before_;
};

class AddWrinkle : public MaskCommand {
 public:
  explicit AddWrinkle(Wrinkle w) : w_(std::move(w)) {}
  Status apply(WrinkleMask& m) override {
    if (m.findWrinkle(w_.id)) return Error{"a wrinkle named '" + w_.id + "' already exists"};
    m.wrinkles.push_back(w_);
    if (Status st = validateMask(m); !st) {
      m.wrinkles.pop_back();
      return st;
    }
    return {};
  }
  void revert(WrinkleMask& m) override { m.wrinkles.pop_back(); }
  std::string label() const override { return "Add wrinkle " + w_.id; }

 private:
  Wrinkle w_;
};

class RenameWrinkle : public MaskCommand {
 public:
  RenameWrinkle(std::string id, std::string to) : id_(std::move(id)), to_(std::move(to)) {}
  Status apply(WrinkleMask& m) override {
    Wrinkle* w = m.findWrinkle(id_);
    if (!w) return Error{"no wrinkle named '" + id_ + "'"};
    if (to_.empty()) return Error{"a wrinkle id cannot be empty"};
    if (to_ != id_ && m.findWrinkle(to_))
      return Error{"a wrinkle named '" + to_ + "' already exists"};
    w->id = to_;
    return {};
  }
  void revert(WrinkleMask& m) override { m.findWrinkle(to_)->id = id_; }
  std::string label() const override { return "Rename wrinkle " + id_; }

 private:
  std::string id_, to_;
};

class DeleteWrinkle : public MaskCommand {
 public:
  explicit DeleteWrinkle(std::string id) : id_(std::move(id)) {}
  Status apply(WrinkleMask& m) override {
    for (size_t k = 0; k < m.wrinkles.size(); ++k) {
      if (m.wrinkles[k].id != id_) continue;
      index_ = k;
      removed_ = m.wrinkles[k];
      m.wrinkles.erase(m.wrinkles.begin() + long(k));
      return {};
    }
    return Error{"no wrinkle named '" + id_ + "'"};
  }
  void revert(WrinkleMask& m) override {
    m.wrinkles.insert(m.wrinkles.begin() + long(index_), removed_);
  }
  std::string label() const override { return "Delete wrinkle " + id_; }

 private:
  std::string id_;
  size_t index_ = 0;
  Wrinkle removed_;
};

class SetEmphasis : public MaskCommand {
 public:
  SetEmphasis(std::string id, double e) : id_(std::move(id)), to_(e) {}
  Status apply(WrinkleMask& m) override {
    Wrinkle* w = m.findWrinkle(id_);
    if (!w) return Error{"no wrinkle named '" + id_ + "'"};
    if (!std::isfinite(to_) || to_ < 0.0 || to_ > 10.0)
      return Error{"emphasis must be a number in [0, 10]"};
    from_ = w->emphasis;
    w->emphasis = to_;
    return {};
  }
  void revert(WrinkleMask& m) override { m.findWrinkle(id_)->emphasis = from_; }
  std::string label() const override { return "Set emphasis of " + id_; }

 private:
  std::string id_;
  double to_, from_ = 0.0;
};

class MovePoint : public MaskCommand {
 public:
  MovePoint(std::string id, glm::dvec2 uv) : id_(std::move(id)), to_(uv) {}
  Status apply(WrinkleMask& m) override {
    for (CharacteristicPoint& p : m.points) {
      if (p.id != id_) continue;
      if (!std::isfinite(to_.x) || !std::isfinite(to_.y) || to_.x < 0 ||
          to_.x > m.grid.patchesU() || to_.y < 0 || to_.y > m.grid.patchesV())
        return Error{"point '" + id_ + "' cannot move outside the parameter domain"};
      from_ = p.uv;
      p.uv = to_;
      return {};
    }
    return Error{"no characteristic point named '" + id_ + "'"};
  }
  void revert(WrinkleMask& m) override {
    for (CharacteristicPoint& p : m.points)
      if (p.id == id_) p.uv = from_;
  }
  std::string label() const override { return "Move point " + id_; }

 private:
  std::string id_;
  glm::dvec2 to_, from_{0.0};
};

// Maps a parameter of the old surface to the new one after inserting a knot at `at`
// (old patch p = floor(at) is split at local t into two patches): piecewise linear, exact at
// every old knot.
double remapParameter(double x, double at) {
  const int p = int(std::floor(at));
  const double t = at - p;
  if (x <= p) return x;
  if (x >= p + 1) return x + 1.0;
  const double local = x - p;
  return local <= t ? p + local / t : p + 1.0 + (local - t) / (1.0 - t);
}

}  // namespace

Expected<int> insertKnotLineInPlace(WrinkleMask& mask, IsoAxis axis, double at) {
  const int patches = axis == IsoAxis::U ? mask.grid.patchesU() : mask.grid.patchesV();
  if (!std::isfinite(at) || at <= 0.0 || at >= patches)
    return Error{"a knot line must be inserted strictly inside the domain (0, " +
                 std::to_string(patches) + ")"};
  const double frac = at - std::floor(at);
  if (frac < 1e-3 || frac > 1.0 - 1e-3)
    return Error{"a knot line already exists at " + std::to_string(at)};
  const CardinalSurface surface = mask.surface();
  const ControlGrid& old = mask.grid;
  const int p = int(std::floor(at));
  // Old knot p sits at control index p + 1; the new line becomes control index p + 2.
  const int insertAt = p + 2;
  ControlGrid grid(old.nu + (axis == IsoAxis::U ? 1 : 0), old.nv + (axis == IsoAxis::V ? 1 : 0));
  for (int j = 0; j < grid.nv; ++j) {
    for (int i = 0; i < grid.nu; ++i) {
      const int k = axis == IsoAxis::U ? i : j;
      const int oi = axis == IsoAxis::U ? (i < insertAt ? i : i - 1) : i;
      const int oj = axis == IsoAxis::V ? (j < insertAt ? j : j - 1) : j;
      if (k != insertAt) {
        grid.at(i, j) = old.at(oi, oj);
        continue;
      }
      // The new control point samples the old surface on the new knot line; the boundary
      // ring has no surface point, so it keeps the old ring's shape there.
      const int along = axis == IsoAxis::U ? j : i;
      const int alongMax = axis == IsoAxis::U ? old.nv - 1 : old.nu - 1;
      const double s = std::clamp(double(along - 1), 0.0, double(alongMax - 2));
      glm::dvec3 onSurface = axis == IsoAxis::U ? surface.position(at, s) : surface.position(s, at);
      if (along == 0 || along == alongMax) {
        const glm::dvec3 ringA =
            axis == IsoAxis::U ? old.at(insertAt - 1, j) : old.at(i, insertAt - 1);
        const glm::dvec3 ringB = axis == IsoAxis::U ? old.at(insertAt, j) : old.at(i, insertAt);
        const glm::dvec3 innerA = axis == IsoAxis::U ? old.at(insertAt - 1, along == 0 ? 1 : j - 1)
                                                     : old.at(along == 0 ? 1 : i - 1, insertAt - 1);
        const glm::dvec3 innerB = axis == IsoAxis::U ? old.at(insertAt, along == 0 ? 1 : j - 1)
                                                     : old.at(along == 0 ? 1 : i - 1, insertAt);
        onSurface += (1.0 - frac) * (ringA - innerA) + frac * (ringB - innerB);
      }
      grid.at(i, j) = onSurface;
    }
  }
  mask.grid = std::move(grid);
  for (Wrinkle& w : mask.wrinkles) {
    if (w.axis == axis) {
      if (w.line > p) ++w.line;
    } else {
      if (w.from > p) ++w.from;
      if (w.to > p) ++w.to;
    }
  }
  const auto remapUv = [&](glm::dvec2& uv) {
    double& x = axis == IsoAxis::U ? uv.x : uv.y;
    x = remapParameter(x, at);
  };
  // A zone keeps its extent on the surface: its radius becomes the remapped half-span.
  const auto remapZone = [&](MaskZone& z) {
    double& c = axis == IsoAxis::U ? z.centre.x : z.centre.y;
    double& r = axis == IsoAxis::U ? z.radii.x : z.radii.y;
    const double lo = remapParameter(c - r, at), hi = remapParameter(c + r, at);
    c = remapParameter(c, at);
    r = 0.5 * (hi - lo);
  };
  for (CharacteristicPoint& c : mask.points) remapUv(c.uv);
  for (FacialAction& a : mask.actions)
    for (ForceField& f : a.fields) {
      remapUv(f.origin);
      remapUv(f.insertion);
      remapZone(f.zone);
    }
  for (SkinZone& z : mask.skin) remapZone(z.zone);
  return p + 1;
}

std::unique_ptr<MaskCommand> moveControlPoint(int i, int j, glm::dvec3 p) {
  return std::make_unique<MoveControlPoint>(i, j, p);
}
std::unique_ptr<MaskCommand> insertKnotLine(IsoAxis axis, double at) {
  return std::make_unique<InsertKnotLine>(axis, at);
}
std::unique_ptr<MaskCommand> addWrinkle(Wrinkle w) {
  return std::make_unique<AddWrinkle>(std::move(w));
}
std::unique_ptr<MaskCommand> renameWrinkle(std::string id, std::string to) {
  return std::make_unique<RenameWrinkle>(std::move(id), std::move(to));
}
std::unique_ptr<MaskCommand> deleteWrinkle(std::string id) {
  return std::make_unique<DeleteWrinkle>(std::move(id));
}
std::unique_ptr<MaskCommand> setWrinkleEmphasis(std::string id, double e) {
  return std::make_unique<SetEmphasis>(std::move(id), e);
}
std::unique_ptr<MaskCommand> moveCharacteristicPoint(std::string id, glm::dvec2 uv) {
  return std::make_unique<MovePoint>(std::move(id), uv);
}

}  // namespace mimic
