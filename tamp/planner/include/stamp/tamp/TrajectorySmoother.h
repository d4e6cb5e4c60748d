// SPDX-License-Identifier: BSD-3-Clause
// Post-processing of one robot's subproblem path (paper Sec. IV-C, Alg. 1 line 10 "smooth"): the
// space-time RRT + shortcutting leaves a piecewise-linear trajectory with corners; the smoother
// lowers its summed squared acceleration with an optimizer (the paper uses KOMO, its ref. [64];
// here an exact banded quadratic program per joint, or NLopt with a clearance term) while the fixed
// past and the keyframe at the end stay untouched ("parts of the path that have previously been
// fixed can not be altered"). The optimizer only sees joint bounds, velocity limits, an optional
// clearance and a trust region ("tube") around the original; the caller's state check is the
// judge: the smoothed path is kept only if it validates densely.
#pragma once

#include <stamp/scene/Timeline.h>

#include <Eigen/Core>

#include <cstddef>
#include <functional>

namespace stamp::tamp
{
    /** \brief State check of the planner: true if configuration q is valid at time t (no
        collision with the static scene nor with what other robots and parts do at t). */
    using StateValidityFn = std::function<bool(const Eigen::VectorXd &q, double t)>;

    /** \brief Optional clearance: signed distance (m) of configuration q to the nearest obstacle
        at time t, with its gradient with respect to q written to `gradient` (resized by the
        callee to q's size). Used as a soft term only; validity is decided by StateValidityFn. */
    using ClearanceFn = std::function<double(const Eigen::VectorXd &q, double t, Eigen::VectorXd &gradient)>;

    /** \brief Per-joint limits. Each vector is empty (no limit) or of the robot's dimension.
        Continuous joints are plain reals here (unbounded, no wrapping), as in scene::Timeline. */
    struct JointLimits
    {
        Eigen::VectorXd lower;        ///< position lower bounds (rad or m; -inf allowed)
        Eigen::VectorXd upper;        ///< position upper bounds (>= lower; +inf allowed)
        Eigen::VectorXd maxVelocity;  ///< |dq_j/dt| limits (rad/s or m/s; > 0, +inf allowed)
    };

    /** \brief How TrajectorySmoother minimizes the acceleration cost in the tube. */
    enum class SmoothingMethod
    {
        /** Without a clearance function the problem separates into one convex quadratic program
            per joint: a pentadiagonal Hessian (squared second differences), box bounds (tube and
            position bounds) and two-sided bounds on first differences (velocity limits). Solved
            to optimality by a primal-dual interior-point method (Mehrotra predictor-corrector)
            whose Newton systems are pentadiagonal, O(N) per iteration; the limits are hard
            constraints. With a clearance function Lbfgs is used instead. */
        BandedQp,
        /** NLopt's L-BFGS with the tube and the position bounds as box bounds and the velocity
            limits (and the clearance) as quadratic penalties with increasing weight. */
        Lbfgs,
    };

    /** \brief Tunables of TrajectorySmoother (SI units). All budgets are evaluation counts: the
        result never depends on the machine's speed. */
    struct TrajectorySmootherOptions
    {
        /** Target spacing of the uniform grid the trajectory is re-sampled on (s, > 0). The grid
            has N = ceil(duration / dt) intervals, clamped to [minIntervals, maxIntervals]. */
        double dt{0.1};
        /** Fewest grid intervals (>= 2), so that short trajectories still have interior points. */
        std::size_t minIntervals{4};
        /** Most grid intervals (>= minIntervals): bounds memory and time for long trajectories
            (the spacing then grows above dt). */
        std::size_t maxIntervals{2000};
        /** Trust region: every smoothed grid point stays within this max-norm distance (rad or m
            per joint) of the original trajectory at the same time, so it stays near the
            collision-free original (> 0). */
        double tubeRadius{0.1};
        /** After a failed validation the tube radius near the rejected samples (shrinkWindow) is
            multiplied by this ((0, 1)). Small: near a collision only the original is known to be
            valid (2026-12-24, wall m = 10 seed 1: 0.05 smoothed 78 % of the segments, 0.5 with
            the whole tube shrinking 21 %). */
        double tubeShrink{0.05};
        /** Where the tube shrinks after a failed validation: at the grid points within this time
            (s, >= 0) of a sample the state check rejected, so that corners far from the collision
            keep their full smoothing; +inf shrinks it everywhere (the behaviour up to 7fe2156).
            A failure of the velocity limits shrinks it everywhere. */
        double shrinkWindow{1.0};
        /** Optimizations tried (tube radius r, r * shrink, ...) before the original is returned
            unchanged (>= 1). */
        int maxAttempts{4};
        /** Time step (s, > 0) of the dense validation of the linearly interpolated smoothed
            trajectory with the caller's state check. */
        double validationResolution{0.02};
        /** The optimizer; BandedQp needs no clearance function (Lbfgs is used with one). */
        SmoothingMethod method{SmoothingMethod::BandedQp};
        /** Budget per attempt (>= 10). Lbfgs: objective evaluations, shared by the penalty
            stages. BandedQp: interior-point iterations of each joint's program (it usually
            converges in 10-30; the budget only bounds pathological cases). */
        int maxEvaluations{2000};
        /** The optimizer keeps velocities below (1 - velocityMargin) * maxVelocity, so that the
            result satisfies the true limits exactly despite rounding ([0, 0.5)). */
        double velocityMargin{1e-3};
        /** With a clearance function: the smoothed path is pushed not to come closer to obstacles
            than min(clearanceMargin, the original's clearance at that time) (m, >= 0). */
        double clearanceMargin{0.05};
        /** Smoothing is kept only if it lowers the acceleration cost by at least this fraction
            of the original's ([0, 1)); otherwise the original is returned. */
        double minImprovement{1e-3};
    };

    /** \brief Why the returned trajectory is what it is. */
    enum class SmoothingStatus
    {
        Smoothed,          ///< a smoothed trajectory that validated
        TooFewPoints,      ///< fewer than 3 points: a straight segment, nothing to smooth
        ZeroDuration,      ///< start time == end time
        OutOfBounds,       ///< the original leaves the position bounds: returned as is
        NoImprovement,     ///< the optimizer found nothing (sufficiently) smoother
        ValidationFailed,  ///< every attempt failed the limits or the dense state check
    };

    /** \brief Outcome of TrajectorySmoother::smooth(). */
    struct SmoothingResult
    {
        /** The smoothed trajectory (uniform grid, same start and end time and configuration), or
            the input unchanged when smoothed == false. */
        scene::Trajectory trajectory;
        bool smoothed{false};
        SmoothingStatus status{SmoothingStatus::TooFewPoints};
        /** Integral of |q''|^2 (finite differences on the grid) of the original re-sampled on the
            grid, and of the returned trajectory on the same grid (= costBefore if unchanged). */
        double costBefore{0.0};
        double costAfter{0.0};
        std::size_t gridIntervals{0};  ///< N of the grid (0 if nothing was attempted)
        int attempts{0};               ///< optimizations run
        /** Over all attempts: objective evaluations (Lbfgs) or interior-point iterations summed
            over the joints (BandedQp). */
        int objectiveEvaluations{0};
        int clearanceEvaluations{0};  ///< calls of the clearance function
        int stateChecks{0};           ///< calls of the state check (dense validation)
        int validationFailures{0};    ///< attempts rejected by the state check or the limits
        double tubeRadius{0.0};       ///< smallest tube radius of the accepted attempt (0 if none)
    };

    /** \brief Summed squared acceleration of a trajectory re-sampled (linear interpolation) on a
        uniform grid of `intervals` intervals over its duration: sum_k |q_{k+1} - 2 q_k +
        q_{k-1}|^2 / h^4 * h with h = duration / intervals. 0 for fewer than 2 points, zero
        duration or intervals < 2. */
    double accelerationCost(const scene::Trajectory &trajectory, std::size_t intervals);

    /** \brief Smooths a piecewise-linear, time-parameterized joint trajectory (paper Sec. IV-C).

        Method: re-sample on a uniform grid, minimize the squared second differences of the
        interior grid points inside the tube and the position bounds under the velocity limits
        tightened by velocityMargin (SmoothingMethod: an exact quadratic program per joint, or
        L-BFGS with penalties when there is a clearance term), move the result onto the exact
        constraints if rounding left it outside, then require the true limits exactly and validate
        the linearly interpolated result with the state check every validationResolution seconds
        (the fixed endpoints are the original's and are not re-checked). On failure the tube
        shrinks near the rejected samples (shrinkWindow) and the optimization restarts from the
        original; after maxAttempts the original is returned unchanged. Deterministic. */
    class TrajectorySmoother
    {
    public:
        /** \throws std::invalid_argument when `isValid` is empty, the limits are inconsistent
            (sizes differ, lower > upper, maxVelocity <= 0 or NaN) or an option is out of range. */
        TrajectorySmoother(JointLimits limits, StateValidityFn isValid, ClearanceFn clearance = {},
                           const TrajectorySmootherOptions &options = {});

        const TrajectorySmootherOptions &options() const { return options_; }
        const JointLimits &limits() const { return limits_; }

        /** \brief Smooth `trajectory` (a trajectory whose start and end time are equal is
            returned unchanged, ZeroDuration).
            \throws std::invalid_argument when it is malformed: sizes of times and positions
            differ, positions of different dimension or not that of non-empty limits, non-finite
            values, or times not strictly increasing; std::runtime_error when the clearance
            function returns a gradient of the wrong size; and whatever the state check or the
            clearance function throws (passed on after NLopt has stopped). */
        SmoothingResult smooth(const scene::Trajectory &trajectory) const;

    private:
        JointLimits limits_;
        StateValidityFn isValid_;
        ClearanceFn clearance_;
        TrajectorySmootherOptions options_;
    };
}  // namespace stamp::tamp
