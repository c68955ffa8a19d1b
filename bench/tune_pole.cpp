// The gain search behind the pole demo's defaults (docs/closed_loop.md): a coordinate search
// over the controller's gains, each candidate scored by simulated runs of the closed loop.
//
// usage: tune_pole [--duration T] [--seeds 1,2,3] [--rounds N] [--start kp,ki,kd,n,hkp,hki,hkd,hn]
//
// Score of a gain set (lower is better), over the seeds' runs of T seconds (default 5):
//   a run that falls (|pole angle| > 30 deg) or fails: 1000 + 100 (T - time of the fall)
//   else: the largest |pole angle| in its first second (deg)
//         + 0.2 x the largest |pole angle| over the whole run (deg)
//         + 100 x max(0, largest hand excursion - 0.10 m)
// and the score is the worst seed's. The search: for each gain in turn, try it times and
// divided by a factor (a gain at 0 tries a small start value), keep what lowers the score;
// after a round without improvement the factor shrinks (2, 1.41, 1.19, 1.09). Deterministic:
// the same start gives the same path and the same result.
// The reach term (PoleGains::reach_*) is not searched: it stays the default's.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "pole_demo.h"

using namespace sinew::stub;

namespace {

std::vector<double> to_vector(const PoleGains &g) {
    return {g.kp, g.ki, g.kd, g.n, g.hand_kp, g.hand_ki, g.hand_kd, g.hand_n};
}
// The eight PID gains from v; the reach term stays the default's.
PoleGains from_vector(const std::vector<double> &v) {
    PoleGains g = default_pole_gains();
    g.kp = v[0], g.ki = v[1], g.kd = v[2], g.n = v[3];
    g.hand_kp = v[4], g.hand_ki = v[5], g.hand_kd = v[6], g.hand_n = v[7];
    return g;
}
const char *const kNames[8] = {"kp", "ki", "kd", "n", "hand_kp", "hand_ki", "hand_kd", "hand_n"};
// A small value to try for a gain at 0.
const double kStartValue[8] = {100, 10, 10, 50, 0.01, 0.01, 0.01, 50};

struct Score {
    double value = 0, angle_1s = 0, angle_all = 0, excursion = 0;
};

Score score(const PoleSetup &setup, const PoleGains &g, double duration,
            const std::vector<unsigned> &seeds) {
    Score worst;
    worst.value = -1;
    for (unsigned seed : seeds) {
        PoleDemoOptions o;
        o.controller = PoleController::Pid;  // this search tunes the PID's gains
        o.duration = duration;
        o.seed = seed;
        o.gains = g;
        o.stop_angle_deg = 30;
        PoleDemoResult r = run_pole_demo(o, setup);
        Score s;
        for (size_t i = 0; i < r.t.size(); ++i)
            if (r.t[i] <= 1.0)
                s.angle_1s = std::max(s.angle_1s, std::fabs(r.pole_angle[i]) * 180 / M_PI);
        s.angle_all = r.max_pole_angle_deg;
        s.excursion = r.max_hand_excursion;
        if (r.stopped || r.fall_time >= 0)
            s.value = 1000 + 100 * (duration - std::max(0.0, r.fall_time));
        else
            s.value = s.angle_1s + 0.2 * s.angle_all + 100 * std::max(0.0, s.excursion - 0.10);
        if (s.value > worst.value) worst = s;
    }
    return worst;
}

}  // namespace

int main(int argc, char **argv) {
    double duration = 5;
    int rounds = 12;
    std::vector<unsigned> seeds{1, 2, 3};
    std::vector<double> x = to_vector(default_pole_gains());
    for (int i = 1; i + 1 < argc; i += 2) {
        std::string a = argv[i], v = argv[i + 1];
        std::stringstream ss(v);
        std::string item;
        if (a == "--duration") {
            duration = std::stod(v);
        } else if (a == "--rounds") {
            rounds = std::stoi(v);
        } else if (a == "--seeds") {
            seeds.clear();
            while (std::getline(ss, item, ','))
                seeds.push_back(static_cast<unsigned>(std::stoul(item)));
        } else if (a == "--start") {
            x.clear();
            while (std::getline(ss, item, ',')) x.push_back(std::stod(item));
            if (x.size() != 8) {
                std::fprintf(stderr, "--start needs 8 values\n");
                return 2;
            }
        } else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    PoleSetup setup;
    prepare_pole_setup(setup, std::string(SINEW_SOURCE_DIR) + "/models/arm26_pole.osim", "");
    Score best = score(setup, from_vector(x), duration, seeds);
    auto show = [&](const char *what, const std::vector<double> &g, const Score &s) {
        std::printf("%-10s score %9.4f | 1 s max %.4f deg | %.0f s max %.4f deg | hand %.4f m | ",
                    what, s.value, s.angle_1s, duration, s.angle_all, s.excursion);
        for (int k = 0; k < 8; ++k) std::printf("%s%.6g", k ? "," : "", g[k]);
        std::printf("\n");
        std::fflush(stdout);
    };
    show("start", x, best);
    double factor = 2.0;
    for (int round = 1; round <= rounds && factor > 1.05; ++round) {
        bool improved = false;
        for (int k = 0; k < 8; ++k) {
            if (k == 3 || k == 7) continue;  // the derivative filters stay at N = 100
            for (int dir = 0; dir < 2; ++dir) {
                std::vector<double> y = x;
                if (y[k] == 0)
                    y[k] = dir == 0 ? kStartValue[k] : 0;
                else
                    y[k] = dir == 0 ? y[k] * factor : y[k] / factor;
                if (y[k] == x[k]) continue;
                Score s = score(setup, from_vector(y), duration, seeds);
                if (s.value < best.value) {
                    best = s;
                    x = y;
                    improved = true;
                    char what[32];
                    std::snprintf(what, sizeof what, "r%d %s", round, kNames[k]);
                    show(what, x, best);
                    break;
                }
            }
        }
        if (!improved) factor = std::sqrt(factor);
    }
    show("best", x, best);
    return 0;
}
