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
#include <ompl/base/goals/GoalSampleableRegion.h>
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
        /** Space-time clearance of doorFree(q, t, t0, m) (0: none known): the wall slab is static
            outside the door; inside the door the door's sides and its opening time bound it; the
            disc moves at 1 m/s, so with u < 1 its distance counts u times. */
        double doorClearance(const std::vector<double> &q, double t, double t0, double m, double u)
        {
            const double x = q[0], y = q[1], tr = t - t0;
            double wall;
            if (x < 2.9 - m)
                wall = 2.9 - m - x;
            else if (x > 3.1 + m)
                wall = x - 3.1 - m;
            else
                wall = std::min({y - (4.5 + m), (5.5 - m) - y, u * (tr - (3.0 + m))});
            const double disc = std::hypot(x - 6.0, y - (-1.0 + tr)) - (0.5 + m);
            return std::max(0.0, std::min(wall, disc * std::min(1.0, u / 1.0)));
        }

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
        /** Space-time clearance of the planner's model (armBallDistance >= kBallRadius + margin),
            link by link: a point of link i (0-based) is at most 0.2 (i - j + 1) m from joint j <= i,
            so a joint-space move of (Euclidean) length d moves it at most
            L_i d = 0.2 sqrt(1 + 4 + ... + (i + 1)^2) d; the ball moves at 0.6 m/s. The links near
            the base, which the ball passes closest, move least. */
        double armBallClearance(const std::vector<double> &q, double t, double margin, double u)
        {
            const auto c = ballCentre(t);
            double x = 0.0, y = 0.0, phi = 0.0, squares = 0.0, best = kInf;
            for (int i = 0; i < kArmLinks; ++i)
            {
                phi += q[i];
                const double nx = x + kLinkLength * std::cos(phi), ny = y + kLinkLength * std::sin(phi);
                squares += static_cast<double>((i + 1) * (i + 1));
                const double gap = segmentPointDistance(x, y, nx, ny, c[0], c[1]) - (kBallRadius + margin);
                if (!(gap > 0.0))
                    return 0.0;
                best = std::min(best, gap / std::max(kLinkLength * std::sqrt(squares), kBallSpeed / u));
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
            {}
            bool isValid(const ob::State *state) const override
            {
                if (!si_->satisfiesBounds(state))
                    return false;
                const auto *q =
                    SpaceTimeStateSpace::getSpaceComponent(state)->as<ob::RealVectorStateSpace::StateType>();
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
        /** A lower bound on the space-time clearance of the planner's model at (q, t), in the
            sense of SpaceTimeMotionValidator::setClearance (u: the validator's clearance speed). */
        using ClearanceBound = std::function<double(const std::vector<double> &q, double t, double u)>;

        void finish(DemoProblem &p, FreeSpacePredicate plannerFree, double resolution, ClearanceBound clearance = {})
        {
            p.si = std::make_shared<ob::SpaceInformation>(p.space);
            p.si->setStateValidityChecker(std::make_shared<PredicateValidityChecker>(p.si, std::move(plannerFree)));
            p.si->setStateValidityCheckingResolution(resolution);
            // Set up the space first so that the validator sees the final segment lengths, then
            // replace the default DiscreteMotionValidator (setMotionValidator needs a new setup()).
            p.si->setup();
            auto mv = std::make_shared<SpaceTimeMotionValidator>(p.si);
            if (clearance)
            {
                const unsigned int dim = p.space->getSpaceComponentSpace()->getDimension();
                const SpaceTimeMotionValidator *raw = mv.get();
                mv->setClearance([clearance, dim, raw](const ob::State *state) {
                    const auto *q =
                        SpaceTimeStateSpace::getSpaceComponent(state)->as<ob::RealVectorStateSpace::StateType>();
                    return clearance(std::vector<double>(q->values, q->values + dim),
                                     SpaceTimeStateSpace::getStateTime(state), raw->getClearanceSpeed());
                });
            }
            p.si->setMotionValidator(mv);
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
            // No obstacles: every state within the bounds is free.
            finish(p, p.isFree, 0.01, [](const std::vector<double> &, double, double) { return kInf; });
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
            finish(
                p, [t0](const std::vector<double> &q, double t) { return doorFree(q, t, t0, kDoorMargin); },
                kDoorResolution,
                [t0](const std::vector<double> &q, double t, double u) {
                    return doorClearance(q, t, t0, kDoorMargin, u);
                });
            return p;
        }

        DemoProblem make7dBall()
        {
            DemoProblem p;
            p.name = "7d_ball";
            p.description =
                "planar 7R arm (7 x 0.2 m), joints in [-pi,pi], v_max {1,1,1.2,1.2,1.5,1.5,1.5}; "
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
            finish(
                p,
                [](const std::vector<double> &q, double t) {
                    return armBallDistance(q, t) >= kBallRadius + kArmMargin;
                },
                kArmResolution,
                [](const std::vector<double> &q, double t, double u) { return armBallClearance(q, t, kArmMargin, u); });
            return p;
        }

        DemoProblem make7dDoorWindow()
        {
            DemoProblem p;
            p.name = "7d_door_window";
            p.description =
                "7-D point in [-2,2]^7, v_max 1 per joint, q1: -1 -> 1; slab |q1| <= 0.05 passable "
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
            finish(
                p, [](const std::vector<double> &q, double t) { return slabFree(q, t, kSlabMargin); }, kSlabResolution);
            return p;
        }

        DemoProblem makeGoalWindow()
        {
            DemoProblem p;
            p.name = "goal_window";
            p.description =
                "[0,10]^2, v_max 1, (1,5) -> (9,5); static box [4,6]x[3,7]; TimedGoal window [12,13] "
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
            finish(
                p, [](const std::vector<double> &q, double) { return boxFree(q, kBoxMargin); }, 0.001,
                [](const std::vector<double> &q, double, double) {
                    // Distance to the static (inflated) box; 0 on or inside it.
                    const double dx = std::max({4.0 - kBoxMargin - q[0], 0.0, q[0] - 6.0 - kBoxMargin});
                    const double dy = std::max({3.0 - kBoxMargin - q[1], 0.0, q[1] - 7.0 - kBoxMargin});
                    return std::hypot(dx, dy);
                });
            return p;
        }

        // ---- held-out problems (issue 28) ----------------------------------------------------------
        // Written the way another project would: the exact obstacles are the validity checker (no
        // inflation), OMPL's default checking resolution (1 % of the extent) and a default
        // SpaceTimeMotionValidator (moving_discs declares its obstacles' speed). Whatever a
        // discrete check misses shows up here, so returned paths are checked 10x and 100x finer
        // with the same checker (checkFiner) and densely against the same ground truth.

        /** Space information and problem definition with the exact model as the checker. */
        void finishExact(DemoProblem &p, double maxObstacleSpeed = 0.0)
        {
            p.si = std::make_shared<ob::SpaceInformation>(p.space);
            p.si->setStateValidityChecker(std::make_shared<PredicateValidityChecker>(p.si, p.isFree));
            p.si->setup();
            auto mv = std::make_shared<SpaceTimeMotionValidator>(p.si);
            // The same as setMaxObstacleSpeed(maxObstacleSpeed), spelled with the older
            // setTimeResolution so that these problems also build against earlier versions (the
            // benchmark compares with one).
            if (maxObstacleSpeed > 0.0)
                mv->setTimeResolution(p.space->getSpaceComponentSpace()->getLongestValidSegmentLength() /
                                      maxObstacleSpeed);
            p.si->setMotionValidator(mv);
            p.si->setup();
            p.pdef = std::make_shared<ob::ProblemDefinition>(p.si);
            ob::ScopedState<> start(p.space);
            setState(start.get(), p.start, p.startTime);
            p.pdef->addStartState(start);
            p.pdef->setGoal(makeGoal(p));
        }

        // door2d: upstream OMPL's 2d_door demo in kind; a wall |x| <= 0.1 across [-1,1]^2 with a
        // door |y| <= 0.2 that is open from t = 3 (closed intervals: the boundary is wall).
        bool door2dFree(const std::vector<double> &q, double t)
        {
            return !(std::abs(q[0]) <= 0.1 && !(std::abs(q[1]) <= 0.2 && t >= 3.0));
        }

        DemoProblem makeDoor2d()
        {
            DemoProblem p;
            p.name = "door2d";
            p.description =
                "[-1,1]^2, v_max 1, (-0.8,0) -> (0.8,0); wall |x| <= 0.1 with a door |y| <= 0.2 open "
                "for t >= 3; exact checker, default resolution";
            p.space = scalarSpace(makeBox(2, -1.0, 1.0), 1.0);
            p.start = {-0.8, 0.0};
            p.goal = {0.8, 0.0};
            p.goalTimeLo = 0.0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = 1.6;
            // Exact: the wall face x = -0.1 is reached at t = 3 at the earliest, then 0.9 m at 1 m/s.
            p.bestKnownArrival = 3.9;
            p.optimumKnown = true;
            p.baselineArrival = 6.0;
            p.isFree = door2dFree;
            finishExact(p);
            return p;
        }

        // door7d: a wall |q0| < 0.1 across [-3,3]^7 with a hole |(q1..q6)| < 1.2 that is open only
        // for 8 <= t <= 14; -1.5 -> +1.5 in every joint, v_max 1 (Euclidean).
        constexpr double kHoleRadius = 1.2;
        bool door7dFree(const std::vector<double> &q, double t)
        {
            if (!(std::abs(q[0]) < 0.1))
                return true;
            double r2 = 0.0;
            for (std::size_t i = 1; i < q.size(); ++i)
                r2 += q[i] * q[i];
            return r2 < kHoleRadius * kHoleRadius && t >= 8.0 && t <= 14.0;
        }
        // Optimum: at the wall face q0 = -0.1 at t = 8 with (q1..q6) on the hole's rim towards the
        // goal (1.2 / sqrt(6) each), straight through (0.2), then straight to the goal at full speed.
        double door7dOptimum()
        {
            const double rim = kHoleRadius / std::sqrt(6.0);
            return 8.0 + 0.2 + std::sqrt(1.4 * 1.4 + 6.0 * (1.5 - rim) * (1.5 - rim));
        }

        DemoProblem makeDoor7d()
        {
            DemoProblem p;
            p.name = "door7d";
            p.description =
                "[-3,3]^7, v_max 1, -1.5 -> +1.5 in every joint; wall |q0| < 0.1 with a hole "
                "|q1..q6| < 1.2 open only for 8 <= t <= 14; exact checker, default resolution";
            p.space = scalarSpace(makeBox(7, -3.0, 3.0), 1.0);
            p.start = std::vector<double>(7, -1.5);
            p.goal = std::vector<double>(7, 1.5);
            p.goalTimeLo = 0.0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = 3.0 * std::sqrt(7.0);  // 7.94
            p.bestKnownArrival = door7dOptimum();        // 11.0428
            p.optimumKnown = true;
            p.baselineArrival = 17.0;
            p.isFree = door7dFree;
            finishExact(p);
            return p;
        }

        // moving_discs: four discs of radius 0.5 sweep across the straight line y = 5, each reaching
        // it when a robot going straight at full speed would be there. Up to 2 m/s, faster than the
        // robot: the problem declares that speed to the motion validator.
        struct SweepingDisc
        {
            double x, speed;
        };
        constexpr std::array<SweepingDisc, 4> kDiscs{{{2.5, 1.0}, {4.5, -1.5}, {6.5, 2.0}, {8.0, -1.0}}};
        bool discsFree(const std::vector<double> &q, double t)
        {
            for (const SweepingDisc &d : kDiscs)
            {
                const double y = 5.0 + d.speed * (t - (d.x - 0.5));
                if ((q[0] - d.x) * (q[0] - d.x) + (q[1] - y) * (q[1] - y) <= 0.25)
                    return false;
            }
            return true;
        }

        DemoProblem makeMovingDiscs()
        {
            DemoProblem p;
            p.name = "moving_discs";
            p.description =
                "[0,10]^2, v_max 1, (0.5,5) -> (9.5,5); four discs r=0.5 at x = 2.5, 4.5, 6.5, 8 "
                "crossing y = 5 at 1, 1.5, 2, 1 m/s when a straight run would be there";
            p.space = scalarSpace(makeBox(2, 0.0, 10.0), 1.0);
            p.start = {0.5, 5.0};
            p.goal = {9.5, 5.0};
            p.goalTimeLo = 0.0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = 9.0;
            p.bestKnownArrival = 9.0;  // no optimum known: ratios are against the lower bound
            p.baselineArrival = 14.0;
            p.isFree = discsFree;
            finishExact(p, 2.0);
            return p;
        }

        // narrow_moving_passage: a wall x in [4.9, 5.1] passable only through a gap of 0.5 m whose
        // centre moves up the wall at 0.5 m/s (y = 1 + 0.5 t).
        bool passageFree(const std::vector<double> &q, double t)
        {
            if (q[0] < 4.9 || q[0] > 5.1)
                return true;
            return std::abs(q[1] - (1.0 + 0.5 * t)) < 0.25;
        }

        DemoProblem makeNarrowPassage()
        {
            DemoProblem p;
            p.name = "narrow_passage";
            p.description =
                "[0,10]^2, v_max 1, (1,5) -> (9,5); wall x in [4.9,5.1] with a 0.5 m gap whose centre "
                "moves up at 0.5 m/s (y = 1 + 0.5 t)";
            p.space = scalarSpace(makeBox(2, 0.0, 10.0), 1.0);
            p.start = {1.0, 5.0};
            p.goal = {9.0, 5.0};
            p.goalTimeLo = 0.0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = 8.0;
            p.bestKnownArrival = 8.0;  // no optimum known: ratios are against the lower bound
            p.baselineArrival = 13.0;
            p.isFree = passageFree;
            finishExact(p);
            return p;
        }

        // late_goal_region: the goal is a region (a disc of radius 0.1 around (0.8, 0), sampled by
        // a GoalSampleableRegion), covered by an obstacle of the same shape until t = 6.
        constexpr double kGoalRegionRadius = 0.1;
        constexpr double kGoalOpens = 6.0;
        bool lateGoalFree(const std::vector<double> &q, double t)
        {
            const double dx = q[0] - 0.8, dy = q[1];
            return !(t < kGoalOpens && dx * dx + dy * dy <= kGoalRegionRadius * kGoalRegionRadius);
        }

        /** A disc of goal configurations; the time of a sample is the planner's to choose. */
        class DiscGoal : public ob::GoalSampleableRegion
        {
        public:
            DiscGoal(const ob::SpaceInformationPtr &si, std::vector<double> centre, double radius)
              : ob::GoalSampleableRegion(si), centre_(std::move(centre)), radius_(radius)
            {
                setThreshold(0.0);
                rng_.setLocalSeed(4242u);  // the goal's own samples are reproducible too
            }
            double distanceGoal(const ob::State *st) const override
            {
                const auto *q = SpaceTimeStateSpace::getSpaceComponent(st)->as<ob::RealVectorStateSpace::StateType>();
                double d2 = 0.0;
                for (std::size_t i = 0; i < centre_.size(); ++i)
                    d2 += (q->values[i] - centre_[i]) * (q->values[i] - centre_[i]);
                return std::max(0.0, std::sqrt(d2) - radius_);
            }
            void sampleGoal(ob::State *st) const override
            {
                const double r = radius_ * std::sqrt(rng_.uniform01()), phi = rng_.uniformReal(-M_PI, M_PI);
                setState(st, {centre_[0] + r * std::cos(phi), centre_[1] + r * std::sin(phi)}, 0.0);
            }
            unsigned int maxSampleCount() const override { return std::numeric_limits<unsigned int>::max(); }

        private:
            std::vector<double> centre_;
            double radius_;
            mutable ompl::RNG rng_;
        };

        DemoProblem makeLateGoalRegion()
        {
            DemoProblem p;
            p.name = "late_goal_region";
            p.description =
                "[-1,1]^2, v_max 1, (-0.8,0) -> disc r=0.1 around (0.8,0) (a goal region), covered by an "
                "obstacle until t = 6";
            p.space = scalarSpace(makeBox(2, -1.0, 1.0), 1.0);
            p.start = {-0.8, 0.0};
            p.goal = {0.8, 0.0};
            p.goalRadius = kGoalRegionRadius;
            p.goalTimeLo = 0.0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = 1.5;
            // Exact: the region's rim is free from t = 6 on and can be reached long before.
            p.bestKnownArrival = kGoalOpens;
            p.optimumKnown = true;
            p.baselineArrival = 9.0;
            p.isFree = lateGoalFree;
            finishExact(p);
            return p;
        }

        // per_joint_limits: a 3-D point with limits {1, 0.5, 0.25}; a ball of radius 0.5 moves
        // along the q0 axis (centre (-2 + 0.5 t, 0, 0)) and meets the straight constant-speed path
        // at the origin at t = 4. The slow third joint makes 8 s the lower bound, and the other two
        // have time to go around the ball: the optimum is the bound (makeWitnessPath).
        bool perJointFree(const std::vector<double> &q, double t)
        {
            const double dx = q[0] - (-2.0 + 0.5 * t);
            return dx * dx + q[1] * q[1] + q[2] * q[2] > 0.25;
        }

        DemoProblem makePerJointLimits()
        {
            DemoProblem p;
            p.name = "per_joint_limits";
            p.description =
                "[-2,2]^3, v_max {1, 0.5, 0.25} per joint, (-1,-1,-1) -> (1,1,1); ball r=0.5 at "
                "(-2 + 0.5 t, 0, 0)";
            p.space = std::make_shared<SpaceTimeStateSpace>(makeBox(3, -2.0, 2.0), std::vector<double>{1.0, 0.5, 0.25});
            p.start = {-1.0, -1.0, -1.0};
            p.goal = {1.0, 1.0, 1.0};
            p.goalTimeLo = 0.0;
            p.goalTimeHi = kInf;
            p.lowerBoundArrival = 8.0;
            p.bestKnownArrival = 8.0;
            p.optimumKnown = true;
            p.baselineArrival = 12.0;
            p.isFree = perJointFree;
            finishExact(p);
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
        return {"1d",     "2d_door", "7d_ball",      "7d_door_window", "goal_window",      "start_100",
                "door2d", "door7d",  "moving_discs", "narrow_passage", "late_goal_region", "per_joint_limits"};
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
        if (name == "door2d")
            return makeDoor2d();
        if (name == "door7d")
            return makeDoor7d();
        if (name == "moving_discs")
            return makeMovingDiscs();
        if (name == "narrow_passage")
            return makeNarrowPassage();
        if (name == "late_goal_region")
            return makeLateGoalRegion();
        if (name == "per_joint_limits")
            return makePerJointLimits();
        throw std::invalid_argument("unknown space-time demo problem '" + name + "'");
    }

    ob::GoalPtr makeGoal(const DemoProblem &problem)
    {
        if (problem.goalRadius > 0.0)
            return std::make_shared<DiscGoal>(problem.si, problem.goal, problem.goalRadius);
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

    PathCheck validatePath(const DemoProblem &problem, const og::PathGeometric &path, double timeStep, double spaceStep)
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
            const double steps =
                std::max({1.0, std::ceil(dt / timeStep), std::ceil(norm(qs[k + 1], qs[k]) / spaceStep)});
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

        if (problem.goalRadius > 0.0)
        {
            if (norm(qs[n - 1], problem.goal) > problem.goalRadius + 1e-9)
                return fail("does not end in the goal region (distance " + fmt(norm(qs[n - 1], problem.goal)) + ")");
        }
        else if (maxAbsDiff(qs[n - 1], problem.goal) > 1e-6)
            return fail("does not end at the goal configuration (max deviation " +
                        fmt(maxAbsDiff(qs[n - 1], problem.goal)) + ")");
        const double arrival = ts[n - 1];
        if (arrival < problem.goalTimeLo - kBoundTol || arrival > problem.goalTimeHi + kBoundTol)
            return fail("arrival " + fmt(arrival) + " outside the goal window [" + fmt(problem.goalTimeLo) + ", " +
                        fmt(problem.goalTimeHi) + "]");
        return {true, {}};
    }

    PathCheck checkFiner(const DemoProblem &problem, const og::PathGeometric &path, double factor)
    {
        auto fail = [](std::string why) { return PathCheck{false, std::move(why)}; };
        const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(problem.si->getMotionValidator().get());
        if (mv == nullptr || !(factor >= 1.0))
            return fail("no SpaceTimeMotionValidator or a factor below 1");
        const ob::StateSpacePtr &q = problem.space->getSpaceComponentSpace();
        const double segment = q->getLongestValidSegmentLength() / factor;
        const double dt = mv->getTimeResolution() / factor;
        ob::State *s = problem.si->allocState();
        std::string why;
        for (std::size_t k = 0; k < path.getStateCount() && why.empty(); ++k)
        {
            const ob::State *b = path.getState(k);
            if (!problem.si->isValid(b))
            {
                why = "state " + std::to_string(k) + " is invalid";
                break;
            }
            if (k == 0)
                continue;
            const ob::State *a = path.getState(k - 1);
            if (!problem.space->isReachable(a, b))
            {
                why = "segment " + std::to_string(k - 1) + ": not reachable (time or velocity)";
                break;
            }
            const double d =
                q->distance(SpaceTimeStateSpace::getSpaceComponent(a), SpaceTimeStateSpace::getSpaceComponent(b));
            const double span = SpaceTimeStateSpace::getStateTime(b) - SpaceTimeStateSpace::getStateTime(a);
            const double n = std::min(1e8, std::max({1.0, std::ceil(d / segment), std::ceil(span / dt)}));
            for (double j = 1.0; j < n; j += 1.0)
            {
                problem.space->interpolate(a, b, j / n, s);
                if (!problem.si->isValid(s))
                {
                    why = "segment " + std::to_string(k - 1) +
                          ": invalid at t = " + fmt(SpaceTimeStateSpace::getStateTime(s)) + " (" + fmt(factor) +
                          "x finer)";
                    break;
                }
            }
        }
        problem.si->freeState(s);
        return why.empty() ? PathCheck{true, {}} : fail(why);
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
            const std::vector<std::array<double, 2>> pts = {
                {2.8995, 4.508816}, {5.634890, 4.395682}, {5.650896, 4.395414}, {5.666776, 4.396560}, {9.5, 5.0}};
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
        if (p.name == "door2d")
            return pathOf(p, {{p.start, 0.0}, {{-0.1, 0.0}, 3.0}, {p.goal, 3.9}});
        if (p.name == "door7d")
        {
            // Just inside the hole's rim (the hole is open: |q1..q6| < 1.2).
            const double rim = kHoleRadius / std::sqrt(6.0) - 1e-9;
            std::vector<double> in(7, rim), out(7, rim);
            in[0] = -0.1;
            out[0] = 0.1;
            const double last = std::sqrt(1.4 * 1.4 + 6.0 * (1.5 - rim) * (1.5 - rim));
            return pathOf(p, {{p.start, 0.0}, {in, 8.0}, {out, 8.2}, {p.goal, 8.2 + last}});
        }
        if (p.name == "late_goal_region")
            return pathOf(p, {{p.start, 0.0}, {{0.6, 0.0}, 5.9}, {{0.7, 0.0}, 6.0}});
        if (p.name == "per_joint_limits")
            return pathOf(p, {{p.start, 0.0}, {{1.0, 1.0, 0.0}, 4.0}, {p.goal, 8.0}});
        throw std::invalid_argument("no witness path for problem '" + p.name + "'");
    }
}  // namespace ompl_st::demo
