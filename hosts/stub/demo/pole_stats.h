// Many runs of the pole demo, one per push seed, in parallel threads (each run loads its own
// plant through its S-function: docs/design_notes.md on threads), and their statistics: what
// `sinew demo pole --seeds A-B` prints and `sinew tune pole` scores.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "pole_demo.h"

namespace sinew::stub {

struct SeedRange {
    std::uint64_t first = 1, last = 1;
    size_t size() const { return static_cast<size_t>(last - first + 1); }
};
// "A-B" (A <= B) or "A"; throws HostError naming the text.
SeedRange parse_seed_range(const std::string &text);
std::string seed_range_text(const SeedRange &range);

struct PoleSeedRun {
    std::uint64_t seed = 0;
    double max_pole_angle_deg = 0;
    double max_hand_excursion = 0;
    bool fell = false;    // past 30 deg (the run ends there)
    std::string failure;  // the run failed (it counts as fallen)
};

// Runs base with each seed of the range for base.duration, in `jobs` threads; the runs end
// once the pole passes 30 deg. Results in seed order.
std::vector<PoleSeedRun> run_pole_seeds(const PoleDemoOptions &base, const PoleSetup &setup,
                                        const SeedRange &seeds, int jobs);

struct PoleSeedStatistics {
    size_t runs = 0;
    double median_angle_deg = 0, p95_angle_deg = 0, worst_angle_deg = 0;
    std::uint64_t worst_angle_seed = 0;
    double max_hand_excursion = 0;
    std::uint64_t max_hand_seed = 0;
    int fell = 0;    // including the failed runs
    int failed = 0;  // runs that could not be completed
};
PoleSeedStatistics pole_seed_statistics(const std::vector<PoleSeedRun> &runs);

// The p-quantile (0..1) of the values, linear between order statistics (numpy's default).
double quantile(std::vector<double> values, double p);

// The per-seed table as .sto: the seed as the first ("time") column, then
// largest_pole_angle_deg, largest_hand_excursion, fell.
void write_seed_table(const std::string &path, const std::vector<PoleSeedRun> &runs);

}  // namespace sinew::stub
