// SPDX-License-Identifier: BSD-3-Clause
// Space-time demo problems (see SpaceTimeDemoProblems.h). Every problem has two models of its
// obstacles: the exact ground truth (DemoProblem::isFree, used by validatePath) and a slightly
// inflated copy used by the planner's StateValidityChecker. The inflation covers what a discrete
// motion check can miss between two checked states (half a spatial segment plus the obstacle's
// motion during half a time step), so a path the planner accepts is valid for the ground truth and
// validatePath() failures point at planner bugs, not at the checking resolution.
#include "problems/SpaceTimeDemoProblems.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "ompl_st/SpaceTimeMotionValidator.h"
#include "ompl_st/TimedGoal.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_st::demo
{
    namespace
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();

        // ---- 2d_door / start_100 -------------------------------------------------------------
        // Wall x in [2.9, 3.1] over all y; door y in [4.5, 5.5] open for t >= t0 + 3. Disc of radius
        // 0.5 at x = 6 with centre y(t) = -1 + (t - t0). All intervals are closed (boundary = obstacle).
        bool doorFree(const std::vector<double> &q, double t, double t0, double m)
        {
            const double x = q[0], y = q[1];
            const double tr = t - t0;
            if (x >= 2.9 - m && x <= 3.1 + m && !(y >= 4.5 + m && y <= 5.5 - m && tr >= 3.0 + m))
                return false;
            const double dx = x - 6.0, dy = y - (-1.0 + tr);
            const double r = 0.5 + m;
            return dx * dx + dy * dy >= r * r;
        }
        // Margin of the planner's model: spatial segment 0.001 * 10 * sqrt(2) = 0.0141 m, time step
        // 0.0141 s; half of each, and the disc moves at 1 m/s: 0.0071 + 0.0071 < 0.02.
        constexpr double kDoorMargin = 0.02;
        constexpr double kDoorResolution = 0.001;

        // ---- 7d_ball --------------------------------------------------------------------------
        constexpr int kArmLinks = 7;
        constexpr double kLinkLength = 0.2;
        constexpr double kBallRadius = 0.2;
        // The ball moves on the line x + y = 0.9 (0.636 m from the base) in the arm's sweep direction,
        // slower than the sweep: centre (0.45, 0.45) + 0.6 m/s (t - 0.45) (-1, 1) / sqrt(2). At t = 0 it
        // is 0.259 m above the stretched start arm and moving away from it; it sits on the goal
        // configuration (the +y axis) for t in (1.04, 1.98) and then leaves for good. It passes too
        // close to the base for the arm to fold out of its way in time, so the arm has to sweep
        // behind it and arrives only after it has left; the straight sweep (arrival pi/2) collides.
        constexpr double kBallTimeOnDiagonal = 0.45;
        constexpr double kBallSpeed = 0.6;
        std::array<double, 2> ballCentre(double t)
        {
            const double s = kBallSpeed * std::sqrt(0.5) * (t - kBallTimeOnDiagonal);
            return {0.45 - s, 0.45 + s};
        }
        double segmentPointDistance(double ax, double ay, double bx, double by, double px, double py)
        {
            const double vx = bx - ax, vy = by - ay;
            const double len2 = vx * vx + vy * vy;
            double s = len2 > 0.0 ? ((px - ax) * vx + (py - ay) * vy) / len2 : 0.0;
            s = std::clamp(s, 0.0, 1.0);
            return std::hypot(ax + s * vx - px, ay + s * vy - py);
        }
        /** Smallest distance between the ball centre at time t and any link of the planar arm. */
        double armBallDistance(const std::vector<double> &q, double t)
        {
            const auto c = ballCentre(t);
            double x = 0.0, y = 0.0, phi = 0.0, best = kInf;
            for (int i = 0; i < kArmLinks; ++i)
            {
                phi += q[i];
                const double nx = x + kLinkLength * std::cos(phi), ny = y + kLinkLength * std::sin(phi);
                best = std::min(best, segmentPointDistance(x, y, nx, ny, c[0], c[1]));
                x = nx;
                y = ny;
            }
            return best;
        }
        // Spatial segment 0.0006 * 2 pi sqrt(7) = 0.00997 rad (Euclidean in joint space); a point of
        // the arm moves at most 0.00997 * 0.2 * sqrt(1 + 4 + ... + 49) = 0.0236 m per segment, the
        // ball 0.6 m/s * 0.00997 s per time step; half of both is 0.0148 < 0.02.
        constexpr double kArmMargin = 0.02;
        constexpr double kArmResolution = 0.0006;

        // ---- 7d_door_window --------------------------------------------------------------------
        // Slab |q1| <= 0.05 blocked except the door |q_i| <= kDoorHalfWidth (i = 2..7) during t in
        // [8, 14]. The problem tests waiting for a door that is open only for a while; its half
        // width 1.0 (a quarter of the door dimensions' range each, 1/64 of the slab) keeps it from
        // also being a needle-in-a-haystack passage in space (with 0.5, 1/4096 of the slab, a few
        // seeds in 100 needed more than 1 s with any of the planners we tried).
        constexpr double kDoorHalfWidth = 1.0;
        bool slabFree(const std::vector<double> &q, double t, double m)
        {
            if (std::abs(q[0]) > 0.05 + m)
                return true;  // outside the slab
            if (t < 8.0 + m || t > 14.0 - m)
                return false;
            for (std::size_t i = 1; i < q.size(); ++i)
                if (std::abs(q[i]) > kDoorHalfWidth - m)
                    return false;
            return true;
        }
        // Spatial segment 0.001 * 4 sqrt(7) = 0.0106, time step 0.0106 s: half of either < 0.01.
        // (Measured need: without it, 7 of 100 STRRT seeds returned paths that enter the slab a few
        // milliseconds before the door opens, between two checked states.)
        constexpr double kSlabMargin = 0.01;
        constexpr double kSlabResolution = 0.001;

        // ---- goal_window -----------------------------------------------------------------------
        bool boxFree(const std::vector<double> &q, double m)
        {
            return !(q[0] >= 4.0 - m && q[0] <= 6.0 + m && q[1] >= 3.0 - m && q[1] <= 7.0 + m);
        }
        constexpr double kBoxMargin = 0.01;  // static: half a 0.0141 m segment
        constexpr unsigned int kLazyEmptyCalls = 20;

        // ---- shared construction ---------------------------------------------------------------
        class PredicateValidityChecker : public ob::StateValidityChecker
        {
        public:
            PredicateValidityChecker(const ob::SpaceInformationPtr &si, FreeSpacePredicate free)
              : ob::StateValidityChecker(si)
              , free_(std::move(free))
              , dim_(si->getStateSpace()->as<SpaceTimeStateSpace>()->getSpaceComponentSpace()->getDimension())
            {
            }
            bool isValid(const ob::State *state) const override
            {
                if (!si_->satisfiesBounds(state))
                    return false;
                const auto *q = SpaceTimeStateSpace::getSpaceComponent(state)->as<ob::RealVectorStateSpace::StateType>();
                const std::vector<double> values(q->values, q->values + dim_);
                return free_(values, SpaceTimeStateSpace::getStateTime(state));
            }

        private:
            FreeSpacePredicate free_;
            unsigned int dim_;
        };

        ob::StateSpacePtr makeBox(unsigned int dim, double lo, double hi)
        {
            auto q = std::make_shared<ob::RealVectorStateSpace>(dim);
            q->setBounds(lo, hi);
            return q;
        }

        void setState(ob::State *state, const std::vector<double> &q, double t)
        {
            auto *values = SpaceTimeStateSpace::getSpaceComponent(state)->as<ob::RealVectorStateSpace::StateType>();
            for (std::size_t i = 0; i < q.size(); ++i)
                values->values[i] = q[i];
            SpaceTimeStateSpace::setStateTime(state, t);
        }

        /** Space information (checker on the planner's model, resolution, space-time motion
            validator) and problem definition (start + makeGoal()). */
        void finish(DemoProblem &p, FreeSpacePredicate plannerFree, double resolution)
        {
            p.si = std::make_shared<ob::SpaceInformation>(p.space);
            p.si->setStateValidityChecker(std::make_shared<PredicateValidityChecker>(p.si, std::move(plannerFree)));
            p.si->setStateValidityCheckingResolution(resolution);
            // Set up the space first so that the validator sees the final segment lengths, then
            // replace the default DiscreteMotionValidator (setMotionValidator needs a new setup()).
            p.si->setup();
            p.si->setMotionValidator(std::make_shared<SpaceTimeMotionValidator>(p.si));
            p.si->setup();

            p.pdef = std::make_shared<ob::ProblemDefinition>(p.si);
            ob::ScopedState<> start(p.space);
            setState(start.get(), p.start, p.startTime);
            p.pdef->addStartState(start);
            p.pdef->setGoal(makeGoal(p));
        }

        SpaceTimeStateSpacePtr scalarSpace(const ob::StateSpacePtr &q, double vMax)
        {
            return std::make_shared<SpaceTimeStateSpace>(q, vMax);
        }

        DemoProblem make1d()
        {
            DemoProblem p;
            p.name = "1d";
            p.description = "q in [0,1], v_max 0.2, time in [0,10], 0 -> 1, no obstacles";
            p.space = scalarSpace(makeBox(1, 0.0, 1.0), 0.2);
            p.space->setTimeBounds(0.0, 10.0);
            p.start = {0.0};
            p.goal = {1.0};
            p.startTime = 0.0;
            p.goalTimeLo = 0.0;
            p.goalTimeHi = 10.0;
            p.lowerBoundArrival = 5.0;  // 1 / 0.2
            p.bestKnownArrival = 5.0;   // analytic: straight at full speed
            p.baselineArrival = 10.0;   // the end of the time bound
            p.isFree = [](const std::vector<double> &, double) { return true; };
            finish(p, p.isFree, 0.01);
            return p;
        }

        DemoProblem makeDoor(const std::string &name, double t0)
        {
            DemoProblem p;
            p.name = name;
            std::ostringstream d;
            d << "[0,10]^2, v_max 1, (0.5,5) -> (9.5,5) from t=" << t0 << "; wall x in [2.9,3.1] with door y in "
              << "[4.5,5.5] open for t >= " << t0 + 3 << "; disc r=0.5 at x=6, y(t) = -1 + (t - " << t0 << ")";
            p.description = d.str();
            p.space = scalarSpace(makeBox(2, 0.0, 10.0), 1.0);
            p.start = {0.5, 5.0};
            p.goal = {9.5, 5.0};
            p.startTime = t0;
            p.goalTimeLo = t0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = t0 + 9.0;  // straight-line distance at 1 m/s
            // Bounds: >= t0 + 9.6 (door reached at t0 + 3, then 6.6 m to the goal). Best known
            // t0 + 9.65059: a witness (makeWitnessPath) from a random local search over paths
            // door -> 3 waypoints -> goal at full speed, obstacles inflated by 0.5 mm, checked every
            // 1 mm (it leaves the door at its bottom and dips to y = 4.395 to pass behind the disc;
            // 9.6497 without the 0.5 mm). STRRT anytime, 10 s, seeds 1-3: 9.6994, 9.7055, 9.7039
            // (its inflated model cannot go below ~9.688).
            p.bestKnownArrival = t0 + 9.6506;
            p.baselineArrival = t0 + 15.0;  // ~1.5 x travel time, rounded up
            p.isFree = [t0](const std::vector<double> &q, double t) { return doorFree(q, t, t0, 0.0); };
            finish(p, [t0](const std::vector<double> &q, double t) { return doorFree(q, t, t0, kDoorMargin); },
                   kDoorResolution);
            return p;
        }

        DemoProblem make7dBall()
        {
            DemoProblem p;
            p.name = "7d_ball";
            p.description = "planar 7R arm (7 x 0.2 m), joints in [-pi,pi], v_max {1,1,1.2,1.2,1.5,1.5,1.5}; "
                            "q1: 0 -> pi/2; ball r=0.2 on x+y=0.9, centre (0.45,0.45)+0.6(t-0.45)(-1,1)/sqrt(2)";
            p.space = std::make_shared<SpaceTimeStateSpace>(makeBox(kArmLinks, -M_PI, M_PI),
                                                            std::vector<double>{1.0, 1.0, 1.2, 1.2, 1.5, 1.5, 1.5});
            p.start = std::vector<double>(kArmLinks, 0.0);
            p.goal = std::vector<double>(kArmLinks, 0.0);
            p.goal[0] = M_PI / 2.0;
            p.startTime = 0.0;
            p.goalTimeLo = 0.0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = M_PI / 2.0;  // joint 1 at 1 rad/s; the straight sweep collides
            // Analytic: the goal configuration itself is in collision until the ball centre passes
            // x = -0.2, at t* = 0.45 + 0.65 sqrt(2) / 0.6 = 1.982065; waiting 0.411268 s and then the
            // straight sweep behind the ball arrives exactly then (bisection on validatePath, see
            // makeWitnessPath). Arriving before the ball reaches the goal (t < 1.04) is impossible
            // (the sweep alone takes pi/2). The planner's inflated model allows 2.029 at best.
            p.bestKnownArrival = 1.98207;
            p.baselineArrival = 3.0;  // 1.5 x 1.982, rounded up
            p.isFree = [](const std::vector<double> &q, double t) { return armBallDistance(q, t) >= kBallRadius; };
            finish(p,
                   [](const std::vector<double> &q, double t) {
                       return armBallDistance(q, t) >= kBallRadius + kArmMargin;
                   },
                   kArmResolution);
            return p;
        }

        DemoProblem make7dDoorWindow()
        {
            DemoProblem p;
            p.name = "7d_door_window";
            p.description = "7-D point in [-2,2]^7, v_max 1 per joint, q1: -1 -> 1; slab |q1| <= 0.05 passable "
                            "only through |q2..q7| <= 1 during t in [8,14]";
            p.space = std::make_shared<SpaceTimeStateSpace>(makeBox(7, -2.0, 2.0), std::vector<double>(7, 1.0));
            p.start = std::vector<double>(7, 0.0);
            p.start[0] = -1.0;
            p.goal = std::vector<double>(7, 0.0);
            p.goal[0] = 1.0;
            p.startTime = 0.0;
            p.goalTimeLo = 0.0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = 2.0;  // |dq1| = 2 at 1 rad/s
            // Analytic: the slab face q1 = -0.05 may be crossed at t >= 8 at the earliest, then
            // 1.05 to the goal at full speed: 9.05 (an infimum: before t = 8 the robot must stay
            // strictly below q1 = -0.05). The planner's inflated model gives 8.01 + 1.06 = 9.07.
            p.bestKnownArrival = 9.05;
            p.baselineArrival = 14.0;  // 1.5 x 9.05 rounded up (still passable: door closes at 14)
            p.isFree = [](const std::vector<double> &q, double t) { return slabFree(q, t, 0.0); };
            finish(p, [](const std::vector<double> &q, double t) { return slabFree(q, t, kSlabMargin); },
                   kSlabResolution);
            return p;
        }

        DemoProblem makeGoalWindow()
        {
            DemoProblem p;
            p.name = "goal_window";
            p.description = "[0,10]^2, v_max 1, (1,5) -> (9,5); static box [4,6]x[3,7]; TimedGoal window [12,13] "
                            "with a lazy sampler that is empty for its first 20 calls";
            p.space = scalarSpace(makeBox(2, 0.0, 10.0), 1.0);
            p.start = {1.0, 5.0};
            p.goal = {9.0, 5.0};
            p.startTime = 0.0;
            p.goalTimeLo = 12.0;
            p.goalTimeHi = 13.0;
            p.lowerBoundArrival = 12.0;  // max(0 + 8 m / 1 m/s, window start)
            p.bestKnownArrival = 12.0;   // analytic: the detour around the box is 9.23 m < 12 m
            p.baselineArrival = 12.5;    // middle of the window
            p.isFree = [](const std::vector<double> &q, double) { return boxFree(q, 0.0); };
            finish(p, [](const std::vector<double> &q, double) { return boxFree(q, kBoxMargin); }, 0.001);
            return p;
        }

        // ---- validation helpers -------------------------------------------------------------------
        std::vector<double> configOf(const DemoProblem &p, const ob::State *state)
        {
            const auto *q = SpaceTimeStateSpace::getSpaceComponent(state)->as<ob::RealVectorStateSpace::StateType>();
            return std::vector<double>(q->values, q->values + p.start.size());
        }

        double norm(const std::vector<double> &a, const std::vector<double> &b)
        {
            double s = 0.0;
            for (std::size_t i = 0; i < a.size(); ++i)
                s += (a[i] - b[i]) * (a[i] - b[i]);
            return std::sqrt(s);
        }

        double maxAbsDiff(const std::vector<double> &a, const std::vector<double> &b)
        {
            double m = 0.0;
            for (std::size_t i = 0; i < a.size(); ++i)
                m = std::max(m, std::abs(a[i] - b[i]));
            return m;
        }

        std::string fmt(double v)
        {
            std::ostringstream s;
            s.precision(9);
            s << v;
            return s.str();
        }

        /** A path through (q, t) waypoints. */
        og::PathGeometric pathOf(const DemoProblem &p, const std::vector<std::pair<std::vector<double>, double>> &wps)
        {
            og::PathGeometric path(p.si);
            ob::State *s = p.si->allocState();
            for (const auto &[q, t] : wps)
            {
                setState(s, q, t);
                path.append(s);
            }
            p.si->freeState(s);
            return path;
        }
    }  // namespace

    std::vector<std::string> problemNames()
    {
        return {"1d", "2d_door", "7d_ball", "7d_door_window", "goal_window", "start_100"};
    }

    DemoProblem makeProblem(const std::string &name)
    {
        if (name == "1d")
            return make1d();
        if (name == "2d_door")
            return makeDoor(name, 0.0);
        if (name == "7d_ball")
            return make7dBall();
        if (name == "7d_door_window")
            return make7dDoorWindow();
        if (name == "goal_window")
            return makeGoalWindow();
        if (name == "start_100")
            return makeDoor(name, 100.0);
        throw std::invalid_argument("unknown space-time demo problem '" + name + "'");
    }

    ob::GoalPtr makeGoal(const DemoProblem &problem)
    {
        if (problem.name != "goal_window")
            return makeFixedTimeGoal(problem, problem.baselineArrival);
        auto goal = std::make_shared<TimedGoal>(problem.si);
        goal->setTimeWindow(problem.goalTimeLo, problem.goalTimeHi);
        // The counter lives in the closure: each new goal starts empty again.
        auto calls = std::make_shared<std::atomic<unsigned int>>(0u);
        const Configuration q = problem.goal;
        goal->setSampler([calls, q](double) -> std::optional<Configuration> {
            if (calls->fetch_add(1u) < kLazyEmptyCalls)
                return std::nullopt;
            return q;
        });
        return goal;
    }

    ob::GoalPtr makeFixedTimeGoal(const DemoProblem &problem, double arrival)
    {
        auto goal = std::make_shared<ob::GoalState>(problem.si);
        ob::ScopedState<> g(problem.space);
        setState(g.get(), problem.goal, arrival);
        goal->setState(g);
        return goal;
    }

    PathCheck validatePath(const DemoProblem &problem, const og::PathGeometric &path, double timeStep,
                           double spaceStep)
    {
        auto fail = [](std::string why) { return PathCheck{false, std::move(why)}; };
        if (!(timeStep > 0.0) || !(spaceStep > 0.0))
            return fail("non-positive checking steps");
        const std::size_t n = path.getStateCount();
        if (n == 0)
            return fail("empty path");
        const std::size_t dim = problem.start.size();

        // Limits and bounds are read from the problem's space: the planner must respect them, and
        // nothing of the planner's (motion validator, distance) takes part in the check.
        const auto &bounds = problem.space->getSpaceComponentSpace()->as<ob::RealVectorStateSpace>()->getBounds();
        const bool timeBounded = problem.space->isTimeBounded();
        const double tMin = timeBounded ? problem.space->getMinTime() : -kInf;
        const double tMax = timeBounded ? problem.space->getMaxTime() : kInf;
        const bool perJoint = problem.space->hasPerDimensionLimits();
        const std::vector<double> &vJoint = problem.space->getVMaxPerDimension();
        const double vScalar = problem.space->getVMax();
        constexpr double kRelTol = 1e-6;
        constexpr double kBoundTol = 1e-9;

        std::vector<std::vector<double>> qs(n);
        std::vector<double> ts(n);
        for (std::size_t k = 0; k < n; ++k)
        {
            qs[k] = configOf(problem, path.getState(k));
            ts[k] = SpaceTimeStateSpace::getStateTime(path.getState(k));
            for (double v : qs[k])
                if (!std::isfinite(v))
                    return fail("state " + std::to_string(k) + " has a non-finite coordinate");
            if (!std::isfinite(ts[k]))
                return fail("state " + std::to_string(k) + " has a non-finite time");
        }

        if (maxAbsDiff(qs[0], problem.start) > 1e-6 || std::abs(ts[0] - problem.startTime) > 1e-6)
            return fail("does not start at the start state (t0 = " + fmt(ts[0]) + ")");

        auto checkPoint = [&](const std::vector<double> &q, double t, const std::string &where) -> std::string {
            for (std::size_t i = 0; i < dim; ++i)
                if (q[i] < bounds.low[i] - kBoundTol || q[i] > bounds.high[i] + kBoundTol)
                    return where + ": coordinate " + std::to_string(i) + " = " + fmt(q[i]) + " out of bounds";
            if (t < tMin - kBoundTol || t > tMax + kBoundTol)
                return where + ": time " + fmt(t) + " out of bounds";
            if (!problem.isFree(q, t))
                return where + ": in collision at t = " + fmt(t);
            return {};
        };

        if (auto why = checkPoint(qs[0], ts[0], "state 0"); !why.empty())
            return fail(why);

        std::vector<double> q(dim);
        for (std::size_t k = 0; k + 1 < n; ++k)
        {
            const std::string seg = "segment " + std::to_string(k) + "->" + std::to_string(k + 1);
            const double dt = ts[k + 1] - ts[k];
            if (!(dt > 0.0))
                return fail(seg + ": time not strictly increasing (" + fmt(ts[k]) + " -> " + fmt(ts[k + 1]) + ")");
            if (perJoint)
            {
                for (std::size_t i = 0; i < dim; ++i)
                {
                    const double speed = std::abs(qs[k + 1][i] - qs[k][i]) / dt;
                    if (speed > vJoint[i] * (1.0 + kRelTol))
                        return fail(seg + ": joint " + std::to_string(i) + " speed " + fmt(speed) + " > limit " +
                                    fmt(vJoint[i]));
                }
            }
            else
            {
                const double speed = norm(qs[k + 1], qs[k]) / dt;
                if (speed > vScalar * (1.0 + kRelTol))
                    return fail(seg + ": speed " + fmt(speed) + " > limit " + fmt(vScalar));
            }
            const double steps = std::max({1.0, std::ceil(dt / timeStep), std::ceil(norm(qs[k + 1], qs[k]) / spaceStep)});
            const auto count = static_cast<std::size_t>(steps);
            for (std::size_t j = 1; j <= count; ++j)
            {
                const double s = static_cast<double>(j) / static_cast<double>(count);
                for (std::size_t i = 0; i < dim; ++i)
                    q[i] = qs[k][i] + s * (qs[k + 1][i] - qs[k][i]);
                const double t = ts[k] + s * dt;
                if (auto why = checkPoint(q, t, seg); !why.empty())
                    return fail(why);
            }
        }

        if (maxAbsDiff(qs[n - 1], problem.goal) > 1e-6)
            return fail("does not end at the goal configuration (max deviation " +
                        fmt(maxAbsDiff(qs[n - 1], problem.goal)) + ")");
        const double arrival = ts[n - 1];
        if (arrival < problem.goalTimeLo - kBoundTol || arrival > problem.goalTimeHi + kBoundTol)
            return fail("arrival " + fmt(arrival) + " outside the goal window [" + fmt(problem.goalTimeLo) + ", " +
                        fmt(problem.goalTimeHi) + "]");
        return {true, {}};
    }

    og::PathGeometric makeWitnessPath(const DemoProblem &p)
    {
        using Waypoints = std::vector<std::pair<std::vector<double>, double>>;
        if (p.name == "1d")
            return pathOf(p, {{{0.0}, 0.0}, {{1.0}, 5.0}});
        if (p.name == "2d_door" || p.name == "start_100")
        {
            // Door reached at its opening time (slower than full speed before), then full speed
            // through the waypoints of the search result (see makeDoor()).
            const double t0 = p.startTime;
            // (Searched with all obstacles inflated by 0.5 mm so that the rounded waypoints stay valid.)
            const std::vector<std::array<double, 2>> pts = {{2.8995, 4.508816},
                                                             {5.634890, 4.395682},
                                                             {5.650896, 4.395414},
                                                             {5.666776, 4.396560},
                                                             {9.5, 5.0}};
            Waypoints w = {{p.start, t0}};
            double t = t0 + 3.0005;
            for (std::size_t i = 0; i < pts.size(); ++i)
            {
                if (i > 0)
                    t += std::hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1]);
                w.push_back({{pts[i][0], pts[i][1]}, t});
            }
            return pathOf(p, w);
        }
        if (p.name == "7d_ball")
        {
            // Wait, then the straight sweep right behind the ball (shortest valid wait 0.411268 s).
            std::vector<double> q0(kArmLinks, 0.0);
            return pathOf(p, {{q0, 0.0}, {q0, 0.4113}, {p.goal, 0.4113 + M_PI / 2.0}});
        }
        if (p.name == "7d_door_window")
        {
            std::vector<double> face(7, 0.0);
            face[0] = -0.05 - 1e-6;  // just outside the closed slab
            return pathOf(p, {{p.start, 0.0}, {face, 0.95 - 1e-6}, {face, 8.0}, {p.goal, 8.0 + 1.05 + 1e-6}});
        }
        if (p.name == "goal_window")
        {
            // Around the box's lower side (9.23 m), slowed down to arrive at the window start.
            const std::vector<std::vector<double>> pts = {{1.0, 5.0}, {3.99, 2.99}, {6.01, 2.99}, {9.0, 5.0}};
            double length = 0.0;
            for (std::size_t i = 1; i < pts.size(); ++i)
                length += norm(pts[i], pts[i - 1]);
            Waypoints w;
            double s = 0.0;
            for (std::size_t i = 0; i < pts.size(); ++i)
            {
                if (i > 0)
                    s += norm(pts[i], pts[i - 1]);
                w.push_back({pts[i], 12.0 * s / length});
            }
            return pathOf(p, w);
        }
        throw std::invalid_argument("no witness path for problem '" + p.name + "'");
    }
}  // namespace ompl_st::demo
