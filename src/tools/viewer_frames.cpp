#include "tools/viewer_frames.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <vector>

#include "io/storage.h"
#include "model/error.h"

namespace sinew {

namespace fs = std::filesystem;

namespace {

std::string on_path(const std::string &name) {
    const char *path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "/usr/bin:/bin");
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        fs::path p = fs::path(dir.empty() ? "." : dir) / name;
        if (access(p.c_str(), X_OK) == 0) return p.string();
    }
    return "";
}

// Runs a program with these arguments (no shell), its output discarded; its exit status.
int run(const std::vector<std::string> &args) {
    std::vector<char *> argv;
    for (const auto &a : args) argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int null = open("/dev/null", O_RDWR);
        if (null >= 0) {
            dup2(null, 0);
            dup2(null, 1);
            dup2(null, 2);
        }
        execv(argv[0], argv.data());
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) return -1;
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string frame_name(int k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "frame_%05d.png", k);
    return buf;
}

}  // namespace

std::string find_chromium(const std::string &explicit_path) {
    if (!explicit_path.empty())
        return access(explicit_path.c_str(), X_OK) == 0 ? explicit_path : "";
    if (const char *env = std::getenv("SINEW_CHROMIUM"); env && *env)
        return access(env, X_OK) == 0 ? env : "";
    for (const char *name : {"chromium", "chromium-browser", "google-chrome"}) {
        std::string p = on_path(name);
        if (!p.empty()) return p;
    }
    return "";
}

FrameResult write_viewer_frames(const FrameOptions &o) {
    if (!(o.fps > 0 && o.fps <= 1000)) throw Error("--fps must be in (0, 1000]");
    if (o.width < 16 || o.width > 8192 || o.height < 16 || o.height > 8192)
        throw Error("--width and --height must be in [16, 8192]");
    const std::string browser = find_chromium(o.browser);
    if (browser.empty())
        throw Error("--frames needs Chromium (apt-get install chromium, or set SINEW_CHROMIUM)");
    create_results_folder(o.directory, "frames folder (--frames)");
    const std::string url = "file://" + fs::absolute(o.html).lexically_normal().string();
    const double span_frames = std::floor((o.t1 - o.t0) * o.fps + 1e-9);
    if (!(span_frames >= 0 && span_frames < 100000))
        throw Error("--frames: " + std::to_string(span_frames) +
                    " frames for the results' time span at --fps; at most 100000");
    const int count = 1 + static_cast<int>(span_frames);
    // A profile of its own, so that runs beside each other (or a user's browser) do not meet.
    std::string profile = (fs::temp_directory_path() / "sinew_view_XXXXXX").string();
    if (mkdtemp(profile.data()) == nullptr) throw Error("cannot create a browser profile folder");
    struct RemoveProfile {
        std::string path;
        ~RemoveProfile() {
            std::error_code ec;
            fs::remove_all(path, ec);
        }
    } remove_profile{profile};
    FrameResult r;
    for (int k = 0; k < count; ++k) {
        char t[40];
        std::snprintf(t, sizeof t, "%.9g", o.t0 + k / o.fps);
        const std::string png = (fs::path(o.directory) / frame_name(k)).string();
        int rc =
            run({browser, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars",
                 "--enable-unsafe-swiftshader", "--user-data-dir=" + profile, "--screenshot=" + png,
                 "--window-size=" + std::to_string(o.width) + "," + std::to_string(o.height),
                 url + "?ui=0&t=" + t});
        if (rc != 0 || !fs::is_regular_file(png))
            throw Error(browser + " failed to take the screenshot " + png + " (exit status " +
                        std::to_string(rc) + ")");
        r.frames = k + 1;
    }
    const std::string ffmpeg = on_path("ffmpeg");
    if (!ffmpeg.empty()) {
        const std::string mp4 = (fs::path(o.directory) / "view.mp4").string();
        char rate[32];
        std::snprintf(rate, sizeof rate, "%g", o.fps);
        int rc = run({ffmpeg, "-y", "-loglevel", "error", "-framerate", rate, "-i",
                      (fs::path(o.directory) / "frame_%05d.png").string(), "-vf",
                      "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p", mp4});
        if (rc != 0) throw Error("ffmpeg failed to join the frames into " + mp4);
        r.mp4 = mp4;
    }
    return r;
}

}  // namespace sinew
