// Runs of a sweep: the pole demo, the forward tool, or a stub-host diagram with ${NAME}
// placeholders, each turned into one table row. A Runner checks every run's values and the
// metrics when it is made (before any run), then is read-only: worker threads share one.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "sweep/sweep_spec.h"

namespace sinew::sweep {

// The metrics a kind of run offers, for messages and docs: "max_pole_angle", "final:STATE" ...
std::vector<std::string> known_metrics(RunKind kind);
// The parameters a kind of run takes ("set:ELEMENT.PROPERTY" for model parameters).
std::vector<std::string> known_parameters(RunKind kind);

class Runner {
  public:
    // Throws sinew::Error naming the spec, the parameter, value or metric when any run could
    // not be made. May take a moment: it prepares what runs share (the pole demo's static
    // optimisation, the model's state names) and builds the model for each model parameter
    // value given.
    explicit Runner(const Spec &spec);
    ~Runner();
    Runner(const Runner &) = delete;
    Runner &operator=(const Runner &) = delete;

    const Spec &spec() const;
    long size() const;  // number of runs
    // The cells of run `index`, in table_header order. Never throws: a run that fails is a row
    // with status "failed" and the message.
    std::vector<std::string> run(long index) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace sinew::sweep
