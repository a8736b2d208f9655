#pragma once
// Frame specifications: the `--frames` argument of `mimic render` and `mimic bake`, in the
// syntax render-farm schedulers and DCC tools use.
//
// Grammar (whitespace around items is ignored, none inside a number):
//   spec  := item ("," item)*
//   item  := frame | frame "-" frame | frame "-" frame "x" step
//   frame := ["-"] digits        (negative frames are allowed, as in Blender)
//   step  := digits              (>= 1)
// Examples: "1-120" (1..120), "1-120x2" (1, 3, ..., 119), "5,8,10-12" (5, 8, 10, 11, 12),
// "-10--5" (-10..-5), "-3-2" (-3..2), "1-10x3,20" (1, 4, 7, 10, 20).
// A range includes both ends; with a step it starts at the first frame and stops at or before
// the last ("1-10x4" is 1, 5, 9).
//
// Result: the frames in the order the spec lists them (render farms hand out frames in that
// order: "100,1-99" renders the hero frame first), each frame once: a later repeat of a frame
// already listed is dropped ("1-5,3" is 1, 2, 3, 4, 5).
//
// Limits: frames must lie in [-kMaxFrameSpecFrame, kMaxFrameSpecFrame] (the scene file's
// bound), and a spec expands to at most kMaxFrameSpecCount frames before duplicates are
// removed, so a typo like "1-1000000000" fails at once rather than allocating gigabytes.
//
// Errors: Error{message} quotes the spec and the offending item and says the problem:
//   frame spec "1,10-5": item "10-5": the range ends before it starts (10 > 5)
//   frame spec "1-": item "1-": missing the last frame of the range
// An empty (or all-blank) spec, or an empty item ("1,,2", "1,"), is an error.

#include <string_view>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic {

inline constexpr int kMaxFrameSpecFrame = 10000000;
inline constexpr long long kMaxFrameSpecCount = 1000000;

Expected<std::vector<int>> parseFrameSpec(std::string_view spec);

}  // namespace mimic
