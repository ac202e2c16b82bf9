#pragma once
/// @file
/// SimOptions as summary.json's provenance shows them, driven by SimOptions' table
/// (sdre/sim/sim_options.hpp: each key's report_path and when it applies).

#include <sdre/sim/sim_options.hpp>

#include <nlohmann/json.hpp>

namespace sdre {

/// The reported keys of `options` as one JSON object: "x0", "t0", "t_final", "integrator",
/// "rel_tol", "abs_tol", "fixed_step", "output_times" (a summary: count, first, last),
/// "control" {"mode", "options"}. A top-level key that does not apply (rel_tol under rk4) is
/// null; a mode's option that does not apply is left out of "control.options".
nlohmann::json SimOptionsJson(const SimOptions& options);

}  // namespace sdre
