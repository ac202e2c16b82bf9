#pragma once
// How the off-policy learners (learning.cpp) and the fixed-size known_b fast path
// (irl_realtime.cpp) read the policy-iteration core's end: one stopping rule from LearnOptions,
// one status and one wording for both. Private to the library.

#include <sdre/control/learning.hpp>
#include <sdre/control/policy_iteration.hpp>

namespace sdre::detail {

/// The stopping rule of LearnOptions (relative scale: StopRule).
StopRule RuleOf(const LearnOptions& o);

/// Whether SetLearnOutcome words a usable end too (the fixed-size fast path words failures only:
/// it allocates nothing on a usable request).
enum class Explain { kAlways, kFailuresOnly };

/// The core's end as a learner's status, iterations, rank (of the last least-squares matrix: the
/// same number on both paths) and one-line message.
void SetLearnOutcome(PiEnd end, const PiTrace& trace, Explain explain, const LearnOptions& o, LearnResult& r);

}  // namespace sdre::detail
