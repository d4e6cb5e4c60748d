// SPDX-License-Identifier: BSD-3-Clause
// The time-embedded decomposition planner (paper Alg. 1) and its subproblem solver (Alg. 2):
// parts are placed one at a time by a subset of the robots, in the order of the heuristic h
// (Eq. 6) with robots offered each part by estimated arrival (Eq. 7's free time plus the drive to
// the part; see RobotOrder); for each subproblem the keyframes (Eq. 4) feed the timed
// goals of a space-time RRT (Alg. 3) per segment, among everything already planned (Eq. 2);
// failed choices are marked infeasible, revisited later, and placements are rewound
// (backtracking) when no choice can place any part. The fixed-time-sampling baseline of Sec. V-C
// uses the same decomposition with every mode switch at a multiple of a period.
#pragma once

#include <stamp/tamp/Plan.h>
#include <stamp/tamp/PlanValidator.h>
#include <stamp/tamp/Problem.h>
#include <stamp/tamp/TaskSequences.h>
#include <stamp/tamp/TrajectorySmoother.h>

#include <stamp/keyframes/KeyframeSolver.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace stamp::tamp
{
    /** \brief When mode switches may happen. */
    enum class SwitchTiming
    {
        Free,        ///< stamp's method: any time, chosen by the space-time planner (Sec. IV-C)
        FixedPeriod  ///< the baseline of Sec. V-C: only at multiples of PlannerOptions::fixedPeriod
    };
    const char *toString(SwitchTiming timing);

    /** \brief In which order the robots are offered a part (Alg. 1 step 2, Sec. IV-D.2). */
    enum class RobotOrder
    {
        /** Eq. 7: by the time the robot becomes free, T_r. */
        Availability,
        /** By T_r plus the straight drive of the robot's base from where it is then to the part's
            start at the base's top speed: the paper's suggested alternative of ranking by the
            estimated finishing time of the subproblem, of which the drive to the part is the
            share that depends on the robot. */
        Arrival,
        /** As Arrival, but no earlier than the part can be picked at all (its place waits for
            the parts below it): the robots that would be there before then would only wait, so
            they rank equal and the one with the shortest drive comes first. The others stay
            free (parked) and the goal area less crowded (tracker issue 25). */
        Readiness
    };
    const char *toString(RobotOrder order);
    /** \brief "availability" / "arrival".
        \throws std::invalid_argument for anything else. */
    RobotOrder parseRobotOrder(const std::string &name);

    /** \brief What the planner reports while it runs. */
    struct PlannerProgress
    {
        std::size_t partsPlaced{0};
        std::size_t partsTotal{0};
        std::string current;  ///< the subproblem being solved, e.g. "brick_03 by mm1: pick place retract"
        double elapsed{0.0};  ///< s
    };

    /** \brief The planner's budgets: how long the whole solve may run, and how many iterations,
        keyframe solves, attempts and rewinds its parts may spend. Only timeLimit is measured in
        seconds; everything else counts, so a run that finishes within the limit does not depend
        on the machine's speed. Ranges in brackets. */
    struct BudgetOptions
    {
        /** s, wall clock of the whole solve [> 0]. Hitting it ends the solve with TimeLimit. */
        double timeLimit{600.0};
        /** ST-RRT iterations per segment (a task's search to its timed goal) before the segment
            counts as failed [100, 1e7]. Default measured in benchmarks/HISTORY.md, "assembly
            benchmark: robots by estimated arrival, 10 000-iteration segments". */
        unsigned int segmentIterations{10000};
        /** ST-RRT iterations of a move to a fixed configuration between tasks (a leave, a robot
            sent home from a goal), shared by its two searches (a quarter, then half) [100, 1e7].
            A failed leave is not fatal: the robot then holds where it is if that stays clear.
            Default measured in benchmarks/HISTORY.md, "Shorter searches for moves". */
        unsigned int moveIterations{5000};
        /** New keyframe solves a segment's goal sampler may run; afterwards it reuses the goal
            configurations found so far at the times the planner asks [1, 100]. */
        unsigned int goalSolvesPerSegment{6};
        /** Consecutive failed keyframe solves after which a segment gives up [1, 100]. */
        unsigned int goalFailuresPerSegment{3};
        unsigned int attemptsPerChoice{2};  ///< Alg. 2 restarts of one (part, robots, sequence) [1, 20]
        unsigned int maxRevisits{1};        ///< retries of choices marked infeasible, per search node [0, 10]
        unsigned int maxBacktracks{20};     ///< placements rewound before giving up [0, 1000]
    };

    /** \brief The space-time search of a segment (Alg. 3 with the timed goals of Eq. 4's
        keyframes): its range, sampling, horizon, anytime phase and motion checks. Ranges in
        brackets. */
    struct SearchOptions
    {
        /** The ST-RRT's range (its longest extension) as a multiple of 0.2 x the search space's
            extent crossed at full speed (STRRT's default range before ompl_st's issue 28) (0, 1].
            Default measured in benchmarks/HISTORY.md, "assembly benchmark: the ST-RRT's range
            halved". */
        double rangeScale{0.5};
        /** rad, [0, pi]: the ST-RRT samples a mobile base's yaw only within half a turn + this
            margin of the segment's start (and 0.5 rad around a fixed goal's yaw); the joint's
            bounds stay its limits. Measured in benchmarks/HISTORY.md, "... a base's yaw sampled
            within half a turn of the start". */
        double yawSampleMargin{0.3};
        double segmentHorizon{120.0};  ///< s, latest arrival of a segment after its start [1, 1e4]
        /** s: when a segment's goal window opens more than this after the robot is free, the
            robot first waits where it is (if that is clear) and the space-time search covers
            only the last waitLead seconds before the window; 0 always searches the whole
            stretch [0, 60]. */
        double waitLead{4.0};
        /** After the first solution of a task's segment (pick, place, retract, handover) the
            space-time search goes on for this share of the iterations that solution took (at
            least 50; STRRT's anytime mode) to find an earlier arrival; 0 returns the first
            solution [0, 10]. Default measured in benchmarks/HISTORY.md, "Arrival improvement". */
        double arrivalImprovement{2.0};
        /** The same for moves to a fixed configuration between tasks (a leave, a robot sent
            home) [0, 10]. Default measured in benchmarks/HISTORY.md, "Arrival improvement". */
        double moveArrivalImprovement{0.5};
        /** Approach every place from above: the space-time search ends with the part its height
            + 2 cm over its goal, then the tool comes straight down (scene::toolLine; the
            solution's retract configuration when the arm cannot reach that high). Default (off)
            measured in benchmarks/HISTORY.md, "assembly benchmark: larger teams, the well ...".
            Not for parts laid against a neighbour already in place: coming straight down, a
            brick slides along the laid one's face higher than a designed contact reaches, and
            the true-shape checks refuse that (wall m = 4 seeds 1-5: infeasible, "the straight
            move down from above is blocked"; measured 2026-12-25, 5b5edb9). */
        bool placeFromAbove{false};
        /** Each segment search draws its samples' and goal roots' time bounds log-uniformly below
            the batch's bound (ompl_st::STRRT::setSampleEarlyTimes) instead of at the bound, so
            that early arrivals keep their weight while the bound grows. Off by default:
            measured against the default, medians (benchmarks/HISTORY.md, "A released tool;
            ... early goal times measured", with arrivalImprovement 1), wall m = 10 makespan
            53.1 -> 48.4 s at 6.63 -> 5.63 s and the pavilion m = 8 320.9 -> 294.9 s, but the
            well m = 5 106.8 -> 128.0 s. */
        bool earlyGoalTimes{false};
        /** rad or m, the ST-RRT's motion check step in joint space [1e-3, 0.1]. A found path is
            re-checked densely at half this step and on the validator's time grid before it is
            used. Default measured in benchmarks/HISTORY.md, "The searches' motion check step". */
        double collisionResolution{0.02};
        double timeResolution{0.02};  ///< s, motion check step in time [1e-3, 0.5]
        /** m, clearance every planned motion keeps from everything it may not touch (round-off
            between the planner's and the validator's poses), in the true shapes; designed
            contacts may come closer by Problem::contactTolerance. Keep it below that tolerance,
            so a tool at its part and a part at its goal stay valid [0, contactTolerance). */
        double clearance{0.0005};
        /** Margin (m) around the region of interest (robot, part start and goal) that bounds the
            base translation joints ("*base_x", "*base_y") while planning a segment [0.5, 20]. */
        double baseRegionMargin{2.0};
    };

    /** \brief What happens to a segment's path after the search (Sec. IV-C): every step keeps
        the path valid, and the dense re-check judges the result. */
    struct PostProcessingOptions
    {
        bool shortcut{true};  ///< random shortcutting [63]
        bool retime{true};    ///< move switches to the earliest valid time
        bool smooth{true};    ///< acceleration smoothing [64] (kept only if valid)
        /** The smoother's budgets: fewer evaluations and attempts than its stand-alone defaults,
            because every segment is smoothed and the dense re-check judges the result anyway. */
        TrajectorySmootherOptions smoothing = [] {
            TrajectorySmootherOptions defaults;
            defaults.maxEvaluations = 400;
            defaults.maxAttempts = 2;
            return defaults;
        }();
    };

    /** \brief Where robots go when they are done (paper end of VI-A) or in the way of the next
        parts. Ranges in brackets. */
    struct ParkingOptions
    {
        /** After its last task a robot drives its base back by this much (m) from the part and
            folds its arm to home, so it does not block later picks and places, when that spot
            keeps clearRadius from the goals still to be laid (and clear of the supply and the
            other robots' spots); else it goes home or to the nearest spot that does. 0 disables
            the move [0, 5]. */
        double leaveDistance{0.8};
        /** m: when no choice can place any next part, robots resting with their tool or base
            within this horizontal distance of one of those parts' goals move away (to a parking
            spot or their initial configuration), and the choices are tried again before
            backtracking; a robot that finished parks at least this far (its base) from the goals
            still to be laid, and a choice that leaves a robot nearer with no move away found is
            rejected [0, 10]. */
        double clearRadius{1.5};
    };

    /** \brief Tunables of the planner: the method at the top, then its budgets, the segments'
        search, the post-processing, the parking of idle robots, and the options of the keyframe
        solver and the final validation. Ranges in brackets; checkOptions() checks them all but
        search.clearance's, which depends on the problem. */
    struct PlannerOptions
    {
        std::uint64_t seed{1};  ///< the same seed gives the same plan
        /** Threads that share the collision checks of each motion and trajectory (one copy of
            the scene each); 0: one per core, at most 4. The plan is the same for any number
            [0, 64]. */
        unsigned int threads{0};
        SwitchTiming timing{SwitchTiming::Free};
        double fixedPeriod{2.0};  ///< s, the baseline's period T [0.1, 60]
        RobotOrder robotOrder{RobotOrder::Readiness};
        /** Robots on standby (RobotSetup::standby) are offered a part only after every other
            robot; false offers them parts like the rest (tracker issue 25: measured at wall
            m = 20, 59.5 s median makespan with all twenty working, the m = 10 plans' 49.3 s with
            ten on standby). */
        bool standbyInReserve{true};
        bool allowHandovers{true};
        BudgetOptions budgets;
        SearchOptions search;
        PostProcessingOptions postProcessing;
        ParkingOptions parking;
        /** The keyframe optimizer (Eq. 4). Its acceptance tolerances are tighter than its own
            defaults: they bound the tool pose, and the part's origin lies up to a part's size away
            from the tool, so 0.1 deg at the tool is about 0.4 mm at the far side of a brick. The
            validator's 1 mm at the part's goal then holds. */
        keyframes::Options keyframes = [] {
            keyframes::Options tight;
            tight.positionTolerance = 5e-4;
            tight.angleTolerance = 0.2 * 3.14159265358979323846 / 180.0;
            return tight;
        }();
        ValidationOptions validation;                           ///< the final independent check
        std::function<void(const PlannerProgress &)> progress;  ///< called after every subproblem
        const std::atomic<bool> *cancel{nullptr};               ///< set to true to stop
    };

    /** \brief How the solve ended. */
    enum class PlanStatus
    {
        Solved,      ///< every part placed and the plan passed the validator
        Infeasible,  ///< the search ran out of choices (reasons in PlanResult::infeasible)
        TimeLimit,
        Cancelled,
        InvalidPlan  ///< a plan was found but the validator rejected it (a planner bug)
    };
    const char *toString(PlanStatus status);

    /** \brief A choice marked infeasible, and why. */
    struct InfeasibleChoice
    {
        std::size_t part{0};
        std::string sequence;  ///< TaskSequence::describe
        std::string stage;     ///< "reach", "placement", "keyframes", "path", "handover"
        std::string reason;
    };

    struct PlanResult
    {
        PlanStatus status{PlanStatus::Infeasible};
        Plan plan;            ///< complete when Solved; otherwise the parts placed so far (for diagnosis)
        std::string message;  ///< one line: what happened (and what blocked it)
        std::vector<InfeasibleChoice> infeasible;
        ValidationReport validation;
        bool solved() const { return status == PlanStatus::Solved; }
    };

    /** \brief The documented range of one numeric option (the brackets above): [low, high], or
        (low, high] when lowOpen; high may be infinite. */
    struct OptionRange
    {
        const char *option;  ///< its path in PlannerOptions, e.g. "search.rangeScale"
        double low;
        double high;
        bool lowOpen;
        const char *unit;                                ///< "s", "m", "rad" or "" (a count or a ratio)
        double (*value)(const PlannerOptions &options);  ///< reads the option
        bool contains(double value) const;               ///< NaN is in no range
        /** "in [0.1, 60] s", "in (0, 1]", "> 0 s" (no upper bound). */
        std::string rule() const;
    };

    /** \brief Every documented numeric range of PlannerOptions, in declaration order: the one
        table checkOptions() applies and the command lines' flags quote. */
    const std::vector<OptionRange> &optionRanges();

    /** \brief The range of \a option ("search.rangeScale").
        \throws std::out_of_range for a name that has no documented range. */
    const OptionRange &optionRange(const std::string &option);

    /** \brief An option outside its documented range. */
    class OptionError : public std::invalid_argument
    {
    public:
        OptionError(const OptionRange &range, double value);
        const OptionRange &range() const { return range_; }
        double value() const { return value_; }

    private:
        OptionRange range_;
        double value_;
    };

    /** \brief Checks every documented range of \a options (optionRanges()) in one place; the
        Planner's constructor, the `stamp` command and the assembly benchmark call it.
        \throws OptionError (a std::invalid_argument) naming the option, its range and the value:
        "PlannerOptions::search.waitLead must be in [0, 60] s, got 99". */
    void checkOptions(const PlannerOptions &options);

    /** \brief Plans a whole assembly problem. One planner per thread. */
    class Planner
    {
    public:
        /** \throws ProblemError when the problem does not validate, std::invalid_argument for
            an option outside its range (checkOptions). */
        explicit Planner(Problem problem, PlannerOptions options = {});
        ~Planner();
        Planner(const Planner &) = delete;
        Planner &operator=(const Planner &) = delete;

        const Problem &problem() const;
        const PlannerOptions &options() const;

        /** \brief Alg. 1 over the whole problem. Infeasible subproblems and spent budgets are
            statuses of the result, not exceptions.
            \throws std::logic_error only on a broken internal invariant (a bug to report). */
        PlanResult solve();

    private:
        struct Impl;
        std::unique_ptr<Impl> impl_;
    };

    /** \brief The threads a `threads` option of 0 stands for: one per core, at most 4 (the checks
        of one motion are a few dozen states; more workers only wait for each other); any other
        value is itself. PlannerOptions::threads and `stamp validate --threads` mean this. */
    unsigned int resolvedThreads(unsigned int threads);

    /** \brief One-call convenience: Planner(problem, options).solve().
        \throws what Planner's constructor and solve() throw. */
    PlanResult plan(const Problem &problem, const PlannerOptions &options = {});
}  // namespace stamp::tamp
