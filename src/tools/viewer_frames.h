// PNG frames (and an MP4) of a `sinew view` page without a display: headless Chromium takes a
// screenshot of the page at each frame time, and ffmpeg, when installed, joins them.
#pragma once
#include <string>

namespace sinew {

struct FrameOptions {
    std::string html;       // the viewer page
    std::string directory;  // frame_00000.png, ... and view.mp4
    double fps = 30;
    double t0 = 0, t1 = 0;  // the span filmed
    int width = 960, height = 720;
    std::string browser;  // empty: $SINEW_CHROMIUM, then chromium on PATH
};

struct FrameResult {
    int frames = 0;
    std::string mp4;  // empty when ffmpeg is not installed
};

// The Chromium executable: `explicit_path`, $SINEW_CHROMIUM, or chromium / chromium-browser /
// google-chrome on PATH; empty if none.
std::string find_chromium(const std::string &explicit_path);

// Throws sinew::Error (no browser, a screenshot that failed, bad fps or size).
FrameResult write_viewer_frames(const FrameOptions &options);

}  // namespace sinew
