#pragma once
// The observers every run has (loop_observer.hpp): the output rows, the cost's quadrature, the
// saturation times, the regulation trend and the wall-clock deadline. Each keeps its own state
// and writes its results into the LoopOutput at the end.

#include <sdre/model/model.hpp>
#include <sdre/sim/simulate.hpp>

#include <memory>
#include <vector>

#include "sim/loop_observer.hpp"

namespace sdre::detail {

/// The observers of a run of `model` under `options`, in the order the driver calls them (the
/// deadline first, so that a run out of time takes no further step).
std::vector<std::unique_ptr<LoopObserver>> StandardObservers(const Model& model, const SimOptions& options);

}  // namespace sdre::detail
