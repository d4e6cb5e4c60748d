// SPDX-License-Identifier: BSD-3-Clause
// What tamp's subproblem solver (paper Alg. 2) asks of the keyframes layer: keyframes for the
// remaining switches of a subproblem, and a time-conditioned goal sampler for the space-time
// planner's timed goal (Sec. IV-C: "it can always query the keyframes optimizer for more keyframes
// consistent with given previous keyframes, i.e. Eq. (4) is solved for the remaining mode-switch
// configurations").
#pragma once

#include <stamp/keyframes/KeyframeSolver.h>

#include <functional>
#include <memory>
#include <optional>
#include <random>

namespace stamp::keyframes
{
    /** \brief Interface used by tamp (so tests can substitute a scripted sampler). */
    class KeyframeSampler
    {
    public:
        virtual ~KeyframeSampler() = default;
        /** Keyframes for all remaining switches of \a problem after \a fixed, at switch \a times
            (one row per robot, fixed tasks included); nullopt when none was found and verified.
            \a warmStart: an earlier solution to start from (see KeyframeSolver::solve), or null.
            \throws std::invalid_argument on an ill-formed subproblem (see KeyframeSolver::solve). */
        virtual std::optional<Keyframes> sample(const Subproblem &problem, const FixedKeyframes &fixed,
                                                const SwitchTimes &times, const Keyframes *warmStart = nullptr) = 0;
    };

    /** \brief The NLopt keyframe optimizer behind the sampler interface; owns its seeded RNG. */
    class OptimizingKeyframeSampler : public KeyframeSampler
    {
    public:
        explicit OptimizingKeyframeSampler(std::uint64_t seed, Options options = {});
        std::optional<Keyframes> sample(const Subproblem &problem, const FixedKeyframes &fixed,
                                        const SwitchTimes &times, const Keyframes *warmStart = nullptr) override;
        KeyframeSolver &solver() { return solver_; }
        std::mt19937_64 &rng() { return rng_; }

    private:
        KeyframeSolver solver_;
        std::mt19937_64 rng_;
    };

    /** \brief What a goal sampler of makeGoalSampler() keeps between its calls. */
    struct GoalSamplerState
    {
        std::optional<Keyframes> lastKeyframes;
        /** A solution for the first solve to start from (consumed by it; see KeyframeSolver::solve):
            later solves start at random, for keyframes of their own. */
        std::optional<Keyframes> warmStart;
    };

    /** \brief Time-conditioned goal sampler for ompl_st's timed goal.

        The next switch is the first unfixed task of robot \a robot. sample(t) puts that switch at
        time t, shifts the robot's later switches (and a handover partner's switches at the same
        time) by the same amount as in \a times, solves Eq. 4 for the whole remaining sequence and
        returns only the next configuration: a keyframe that comes with a feasible remainder (a pick
        with a matching place), never a dead end. The last full solution is kept (\a state->lastKeyframes)
        so tamp can continue from it. The returned function holds references to \a problem,
        \a fixed and \a sampler: they must outlive it.
        \throws std::invalid_argument when \a robot is not a robot of \a problem or all its
        switches are fixed; the returned function throws what KeyframeSampler::sample throws. */
    std::function<std::optional<Eigen::VectorXd>(double t)> makeGoalSampler(
        KeyframeSampler &sampler, const Subproblem &problem, const FixedKeyframes &fixed, const SwitchTimes &times,
        std::size_t robot, std::shared_ptr<GoalSamplerState> state = nullptr);
}  // namespace stamp::keyframes
