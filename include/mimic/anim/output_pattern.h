#pragma once
// OutputPattern: the file names of a batch render, `mimic render --out PATTERN`.
//
// A pattern is a path in which every run of '#' stands for the frame number, zero-padded to the
// run's length (`out/face_####.png`, frame 7 -> `out/face_0007.png`; a number wider than its
// run is written in full, so frame 12345 -> `out/face_12345.png`). A negative frame keeps its
// sign inside the width, as printf's "%0*d" does (frame -7, `####` -> `-007`). Several runs
// are all replaced (`out/####/face_####.exr`). The image format comes from the extension,
// case-insensitively: `.png` (8-bit sRGB) or `.exr` (OpenEXR, linear light plus depth and
// normals).
//
// A pattern without '#' names one file: it is accepted for a single frame and refused for
// several (checkFrames), rather than appending the number as Blender does, so that a typo never
// silently renders a shot into one file overwritten frame after frame.
//
// Pure: no file system access. Errors name the pattern and the problem.

#include <filesystem>
#include <string>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic {

enum class ImageFormat { Png, Exr };

// "png", "exr".
const char* toString(ImageFormat format);

struct OutputPattern {
  std::string text;  // as given
  ImageFormat format = ImageFormat::Png;
  int frameRuns = 0;  // number of '#' runs; 0 = a fixed file name
  int minWidth = 0;   // the shortest run's length (0 without runs)

  // The file of one frame.
  std::filesystem::path path(int frame) const;
  // Ok when every frame gets its own file: refuses several frames without a '#' run.
  Status checkFrames(const std::vector<int>& frames) const;
};

// Checks the pattern: not empty, not a directory (ends in a separator, or names "." or ".."), a
// file name with a stem (`out/####.png` is fine, `out/.png` is not), and a `.png` or `.exr`
// extension (no '#' in the extension).
Expected<OutputPattern> parseOutputPattern(const std::string& text);

}  // namespace mimic
