// The pole demo over many seeds; see pole_stats.h.
#include "pole_stats.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <thread>

#include "host_error.h"
#include "io/storage.h"

namespace sinew::stub {

namespace {

constexpr double kFallDeg = 30.0;

std::uint64_t parse_seed(const std::string &text, const std::string &whole) {
    if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos ||
        text.size() > 18)
        throw HostError("--seeds '" + whole + "': expected A-B or A with whole numbers >= 0");
    return std::stoull(text);
}

PoleSeedRun run_one(const PoleDemoOptions &base, const PoleSetup &setup, std::uint64_t seed) {
    PoleSeedRun out;
    out.seed = seed;
    PoleDemoOptions o = base;
    o.seed = seed;
    o.out_dir.clear();
    if (!(o.stop_angle_deg > 0)) o.stop_angle_deg = kFallDeg;
    try {
        PoleDemoResult r = run_pole_demo(o, setup);
        out.max_pole_angle_deg = r.max_pole_angle_deg;
        out.max_hand_excursion = r.max_hand_excursion;
        out.fell = r.fall_time >= 0 || r.stopped;
    } catch (const std::exception &e) {
        out.failure = e.what();
        out.fell = true;
    }
    return out;
}

}  // namespace

SeedRange parse_seed_range(const std::string &text) {
    SeedRange r;
    const auto dash = text.find('-');
    r.first = parse_seed(text.substr(0, dash), text);
    r.last = dash == std::string::npos ? r.first : parse_seed(text.substr(dash + 1), text);
    if (r.last < r.first) throw HostError("--seeds '" + text + "': the range is empty (A > B)");
    if (r.last - r.first >= 100000) throw HostError("--seeds '" + text + "': at most 100000 seeds");
    return r;
}

std::string seed_range_text(const SeedRange &range) {
    return std::to_string(range.first) + "-" + std::to_string(range.last);
}

std::vector<PoleSeedRun> run_pole_seeds(const PoleDemoOptions &base, const PoleSetup &setup,
                                        const SeedRange &seeds, int jobs) {
    std::vector<PoleSeedRun> runs(seeds.size());
    std::atomic<size_t> next{0};
    auto worker = [&]() {
        for (size_t i = next++; i < runs.size(); i = next++)
            runs[i] = run_one(base, setup, seeds.first + i);
    };
    const size_t threads = std::min(runs.size(), static_cast<size_t>(std::max(1, jobs)));
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto &t : pool) t.join();
    return runs;
}

double quantile(std::vector<double> values, double p) {
    if (values.empty()) return std::nan("");
    std::sort(values.begin(), values.end());
    const double pos = p * static_cast<double>(values.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

PoleSeedStatistics pole_seed_statistics(const std::vector<PoleSeedRun> &runs) {
    PoleSeedStatistics s;
    s.runs = runs.size();
    std::vector<double> angles;
    for (const PoleSeedRun &r : runs) {
        angles.push_back(r.max_pole_angle_deg);
        if (r.max_pole_angle_deg > s.worst_angle_deg || angles.size() == 1) {
            s.worst_angle_deg = r.max_pole_angle_deg;
            s.worst_angle_seed = r.seed;
        }
        if (r.max_hand_excursion > s.max_hand_excursion || angles.size() == 1) {
            s.max_hand_excursion = r.max_hand_excursion;
            s.max_hand_seed = r.seed;
        }
        s.fell += r.fell ? 1 : 0;
        s.failed += r.failure.empty() ? 0 : 1;
    }
    s.median_angle_deg = quantile(angles, 0.5);
    s.p95_angle_deg = quantile(angles, 0.95);
    return s;
}

void write_seed_table(const std::string &path, const std::vector<PoleSeedRun> &runs) {
    Storage st;
    st.name = "pole_seeds";
    st.labels = {"seed", "largest_pole_angle_deg", "largest_hand_excursion", "fell"};
    for (const PoleSeedRun &r : runs)
        st.rows.push_back({static_cast<double>(r.seed), r.max_pole_angle_deg, r.max_hand_excursion,
                           r.fell ? 1.0 : 0.0});
    write_storage(path, st, kRoundTripPrecision);
}

}  // namespace sinew::stub
