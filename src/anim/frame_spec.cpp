#include "mimic/anim/frame_spec.h"

#include <cctype>
#include <string>
#include <unordered_set>

namespace mimic {
namespace {

struct Range {
  long long first = 0, last = 0, step = 1;
};

// A cursor over one item; every parse function leaves an error message in `problem` on failure.
struct ItemParser {
  std::string_view text;
  size_t pos = 0;
  std::string problem;

  bool atEnd() const { return pos == text.size(); }
  char peek() const { return text[pos]; }

  bool fail(std::string message) {
    problem = std::move(message);
    return false;
  }

  std::string rest() const { return std::string(text.substr(pos)); }

  // Digits into a value bounded by `limit`; longer runs are reported, not wrapped.
  bool digits(long long limit, const char* what, long long* out) {
    const size_t start = pos;
    long long v = 0;
    bool tooBig = false;
    while (!atEnd() && std::isdigit(static_cast<unsigned char>(peek()))) {
      if (!tooBig) {
        v = v * 10 + (peek() - '0');
        tooBig = v > limit;
      }
      ++pos;
    }
    if (pos == start) return fail(std::string("expected ") + what + " at \"" + rest() + "\"");
    if (tooBig)
      return fail(std::string(what) + " " + std::string(text.substr(start, pos - start)) +
                  " is out of range (frames lie in [-" + std::to_string(kMaxFrameSpecFrame) + ", " +
                  std::to_string(kMaxFrameSpecFrame) + "])");
    *out = v;
    return true;
  }

  bool frame(const char* what, long long* out) {
    const bool negative = !atEnd() && peek() == '-';
    if (negative) ++pos;
    if (atEnd()) return fail(std::string("missing ") + what);
    if (!digits(kMaxFrameSpecFrame, what, out)) return false;
    if (negative) *out = -*out;
    return true;
  }

  bool range(Range* r) {
    if (!frame("a frame number", &r->first)) return false;
    r->last = r->first;
    if (atEnd()) return true;
    if (peek() == 'x') return fail("a step needs a range, as in 1-10x2");
    if (peek() != '-') return fail("unexpected \"" + rest() + "\"");
    ++pos;
    if (atEnd()) return fail("missing the last frame of the range");
    if (!frame("the last frame of the range", &r->last)) return false;
    if (r->last < r->first)
      return fail("the range ends before it starts (" + std::to_string(r->first) + " > " +
                  std::to_string(r->last) + ")");
    if (atEnd()) return true;
    if (peek() != 'x') return fail("unexpected \"" + rest() + "\"");
    ++pos;
    if (atEnd()) return fail("missing the step after x");
    // The step is bounded by the widest possible range so the digit loop cannot overflow.
    if (!digits(2LL * kMaxFrameSpecFrame + 1, "the step", &r->step)) return false;
    if (r->step < 1) return fail("the step must be at least 1");
    if (!atEnd()) return fail("unexpected \"" + rest() + "\"");
    return true;
  }
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

Expected<std::vector<int>> parseFrameSpec(std::string_view spec) {
  const std::string context = "frame spec \"" + std::string(spec) + "\"";
  if (trim(spec).empty()) return Error{context + ": is empty"};

  std::vector<Range> ranges;
  long long count = 0;
  size_t begin = 0;
  int index = 0;
  while (true) {
    const size_t comma = spec.find(',', begin);
    const std::string_view item =
        trim(spec.substr(begin, comma == std::string_view::npos ? spec.npos : comma - begin));
    ++index;
    if (item.empty())
      return Error{context + ": item " + std::to_string(index) + " is empty (a stray comma?)"};
    ItemParser p{item, 0, {}};
    Range r;
    if (!p.range(&r)) return Error{context + ": item \"" + std::string(item) + "\": " + p.problem};
    // Count before expanding: a huge range is refused without allocating it.
    count += (r.last - r.first) / r.step + 1;
    if (count > kMaxFrameSpecCount)
      return Error{context + ": expands to more than " + std::to_string(kMaxFrameSpecCount) +
                   " frames"};
    ranges.push_back(r);
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }

  std::vector<int> frames;
  frames.reserve(size_t(count));
  std::unordered_set<int> seen;
  seen.reserve(size_t(count));
  for (const Range& r : ranges)
    for (long long f = r.first; f <= r.last; f += r.step)
      if (seen.insert(int(f)).second) frames.push_back(int(f));
  return frames;
}

}  // namespace mimic
