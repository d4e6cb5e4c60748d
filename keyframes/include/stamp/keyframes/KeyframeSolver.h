// SPDX-License-Identifier: BSD-3-Clause
// The keyframe optimizer: solves the paper's Eq. 4 — all remaining mode-switch configurations of a
// subproblem jointly — with NLopt and analytic gradients, randomized restarts (Sec. IV-B), and an
// independent re-verification of every result.
//
// Eq. 4 here:
//   min  c_d = sum_{r,j} w_step |q_{r,j} - q_{r,j-1}|^2 + w_posture |q_{r,j} - home_r|^2_{arm}   (4a)
//   s.t. g_sw: tool pose = X_world_part * X_part_tool(grasp) [* retract offset] at every switch,
//              joint limits (bounds), signed distance >= margin to the world at t_{r,j} and to
//              the robot itself (self-collision), the held part included                   (4b)
//        g_goal: at the place switch the part is at its goal with the pick's grasp              (4c)
// Variables: the configurations at the remaining switches, the continuous grasp parameters
// (position on the chosen face, rotation about the face normal) and, for a handover, the part's
// pose in the air (position + yaw). The face is a discrete choice made per restart.
#pragma once

#include <stamp/keyframes/Grasps.h>
#include <stamp/keyframes/Subproblem.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>

namespace stamp::keyframes
{
    /** \brief Tunables of the keyframe optimizer. Ranges in brackets. The constrained phase is
        NLopt's LD_SLSQP (its AUGLAG variants were measured slower, see keyframes/README.md). */
    struct Options
    {
        double positionTolerance{1e-3};                               // m, re-verification of tool poses [1e-5, 1e-2]
        double angleTolerance{0.5 * 3.14159265358979323846 / 180.0};  // rad, same [1e-4, 0.05]
        double jointLimitTolerance{1e-6};                             // rad or m, re-verification of bounds
        double collisionMargin{0.01};  // m, signed distance required in the optimization [0, 0.1]
        /** m, penetration the re-verification tolerates (the plain check uses margin 0; touching the
            held part by the tool is an allowed contact) [0, 0.01]. */
        double verifyPenetration{1e-3};
        /** m, the part at its goal may penetrate its neighbours by at most this (parts of a wall touch). */
        double goalPenetration{2e-3};
        double retractClearance{0.05};  // m, tool backs off along -z_tool [0.01, 0.3]
        double faceInset{0.03};         // m, tool point at least this far from the face edges [0, 0.1]
        double fingerDepth{0.02};       // m, two-finger: grasp point below the approached face [0, 0.05]
        // ---- budgets: counts only, so a seed gives bit-identical results whatever the machine load ----
        int maxRestarts{30};      // random initializations per solve [1, 1000]
        int maxEvaluations{300};  // NLopt evaluations per restart, constrained phase [20, 10000]
        /** Evaluations of Eq. 4 (cost + constraints at one point) per solve over all restarts and
            both phases; a restart starts only while some remain, and its phases get at most what
            remains [100, 1e6]. */
        long maxTotalEvaluations{6000};
        /** s, optional wall-clock safety net, checked only between restarts. Default: off. A finite
            value makes the result depend on machine load (a restart that would have succeeded may
            not run), i.e. breaks the same-seed-same-result guarantee; use the counts above to bound
            the work instead. [0.01, inf] */
        double timeLimit{std::numeric_limits<double>::infinity()};
        /** Before the constrained solve, minimize the squared constraint violation with LBFGS from
            the random start (SLSQP alone stalls far from feasibility, measured). */
        bool feasibilityPhase{true};
        /** Evaluations of that phase per restart [0, 1000]. 30 would make each solve 8-33 % cheaper
            at the same success rate (keyframes benchmark), but the first verified solutions are
            worse ones: plan makespans 6-19 % longer (tower / wall, 3 seeds; keyframes/README.md). */
        int feasibilityEvaluations{60};
        /** After the constrained phase, at most this many damped Gauss-Newton steps on the
            violated constraints (SLSQP often stops a few mm short; see keyframes/README.md) [0, 100]. */
        int polishIterations{10};
        double stepWeight{1.0};      // w_step of c_d
        double postureWeight{0.05};  // w_posture of c_d (arm joints only)
        /** Collision constraints per keyframe: the this many closest pairs within margin +
            collisionActivation [1, 16]. */
        int collisionConstraintsPerKeyframe{4};
        double collisionActivation{0.1};  // m, distance below which a pair becomes a constraint
        /** Base placement at a random initialization: distance from the part of [min, max] times
            the arm's horizontal reach. */
        double baseDistanceMin{0.3};
        double baseDistanceMax{0.9};
        double initNoise{0.3};  // rad, arm joints around home at initialization
    };

    /** \brief What the solver did (for benchmarks and tamp's metrics). */
    struct SolveStats
    {
        int restarts{0};            // initializations optimized (or cut short by the evaluation budget)
        int skippedUnreachable{0};  // restarts skipped by the reachability pre-check
        int verificationFailures{0};
        long evaluations{0};
        double seconds{0.0};
        std::string failure;  // why the last solve returned nothing (empty on success)
    };

    /** \brief Independent check of one result (residuals and plain collision checks). */
    struct Verification
    {
        bool ok{false};
        double maxPositionError{0.0};  // m
        double maxAngleError{0.0};     // rad
        double maxLimitViolation{0.0};
        double minDistance{0.0};  // m, smallest signed distance at any keyframe (allowed contacts excluded)
        std::string message;      // first failure, empty when ok
    };

    /** \brief Solver for one or more subproblems. Holds per-robot workspaces (kinematics,
        reachability bounds); not thread-safe (one per thread, like the collision world). */
    class KeyframeSolver
    {
    public:
        explicit KeyframeSolver(Options options = {});
        ~KeyframeSolver();
        KeyframeSolver(KeyframeSolver &&) noexcept;
        KeyframeSolver &operator=(KeyframeSolver &&) noexcept;

        const Options &options() const;
        void setOptions(const Options &options);

        /** \brief Eq. 4 for the remaining switches of \a problem given \a fixed, at \a times;
            restarts until a result passes verify() or a budget (Options: restarts, evaluations,
            optional wall clock) is spent. Deterministic: the same problem, options and RNG state give
            bit-identical keyframes (no wall-clock budget by default; no state carried between
            solves affects the result).
            \a warmStart (optional): a solution of the same subproblem, e.g. the one whose earlier
            switch the path planner just reached; its configurations of the switches still free
            start the first restart instead of a random start, when no grasp is left to choose
            (the grasp is fixed by the pick) and no handover pose is free. It is near-feasible, so
            that restart converges in a few evaluations; the later restarts start at random.
            \throws std::invalid_argument on an ill-formed subproblem (unknown end effector, a place
            without pick or take, times of the wrong shape, mismatching handover times). */
        std::optional<Keyframes> solve(const Subproblem &problem, const FixedKeyframes &fixed, const SwitchTimes &times,
                                       std::mt19937_64 &rng, const Keyframes *warmStart = nullptr);
        std::optional<Keyframes> solve(const Subproblem &problem, const SwitchTimes &times, std::mt19937_64 &rng)
        {
            return solve(problem, FixedKeyframes{}, times, rng);
        }

        /** \brief Re-verify \a keyframes against \a problem with plain FCL checks and constraint
            residuals (not the optimizer's word): tool poses within the tolerances, grasp on the face
            within the inset, joint limits, no collision beyond Options::verifyPenetration at any
            keyframe, the part at its goal not penetrating its neighbours.
            \throws std::invalid_argument on an ill-formed subproblem, as solve(). */
        Verification verify(const Subproblem &problem, const Keyframes &keyframes) const;

        /** \brief Cheap reachability pre-check (workspace bounds: base limits + arm reach vs the
            point): could robot r's tool reach a point within \a radius of \a p_world at all?
            \throws std::invalid_argument when the robot has no end effector named robot.endEffector. */
        bool mayReach(const RobotSpec &robot, const Eigen::Vector3d &p_world, double radius);

        /** \brief Lower bound of Sec. IV-D.3: is there any placement configuration (place +
            retract, grasp free) of the part at its goal by one of the robots, collision-free in the
            world at time \a t? Rejects a robot set before the full solve. Uses the reachability
            pre-check first; a few restarts. Each robot's `tasks` are ignored. */
        bool placementFeasible(const Subproblem &problem, double t, std::mt19937_64 &rng, int restarts = 8);

        /** \brief Statistics of the last solve(). */
        const SolveStats &lastStats() const;

    private:
        struct Impl;
        std::unique_ptr<Impl> impl_;
    };
}  // namespace stamp::keyframes
