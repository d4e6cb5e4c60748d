// SPDX-License-Identifier: BSD-3-Clause
#include "SegmentPlanner.h"

#include "PlannerSupport.h"

#include <stamp/tamp/TrajectorySmoother.h>

#include <ompl_st/STRRT.h>
#include <ompl_st/SpaceTimeMotionValidator.h>
#include <ompl_st/SpaceTimePathSimplifier.h>
#include <ompl_st/SpaceTimeStateSpace.h>
#include <ompl_st/TimedGoal.h>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include <algorithm>
#include <atomic>
#include <optional>
#include <stdexcept>
#include <cmath>
#include <limits>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace stamp::tamp::detail
{
    namespace
    {
        using detail::Clock;
        using detail::secondsSince;

        /** A search whose start tree is still its root after this many iterations gives up (see
            planFrom's termination condition). A free start grows in the first few iterations:
            every iteration tries to extend one of the trees, half of them the start tree. */
        constexpr unsigned long kHemmedInIterations = 300;
        /** How many times finer than the search's motion checks a second simplification re-checks
            its shortcuts and moved states, when the first one failed the dense re-check. */
        constexpr unsigned int kCertifyFactor = 10;
        /** Time steps of the search's motion checks by which the first simplification's retiming
            keeps a moved state later than the earliest time that passes (see postProcess). */
        constexpr double kRetimeMarginSteps = 1.0;
        /** s: a start whose hold is run into within this is hemmed in when it does not grow (a
            start that stays clear longer may just need more samples to find its way out). */
        constexpr double kRunIntoWithin = 2.0;
        /** m, accuracy of the narrow phase's distances in the hold and rest checks. */
        constexpr double kHoldSlack = 1e-4;
        /** Checked times from which trajectoryValid shares its intervals out among the workers
            (fewer cost less than handing them over). */
        constexpr std::size_t kMinParallelIntervals = 8;
        /** Interpolated states from which a motion check is shared out among the workers. */
        constexpr unsigned int kMinParallelStates = 4;

        void toState(const Eigen::VectorXd &q, double t, ob::State *state)
        {
            auto *values =
                ompl_st::SpaceTimeStateSpace::getSpaceComponent(state)->as<ob::RealVectorStateSpace::StateType>();
            for (Eigen::Index i = 0; i < q.size(); ++i)
                values->values[i] = q[i];
            ompl_st::SpaceTimeStateSpace::setStateTime(state, t);
        }

        Eigen::VectorXd configurationOf(const ob::State *state, int dof)
        {
            const auto *values =
                ompl_st::SpaceTimeStateSpace::getSpaceComponent(state)->as<ob::RealVectorStateSpace::StateType>();
            Eigen::VectorXd q(dof);
            for (int i = 0; i < dof; ++i)
                q[i] = values->values[i];
            return q;
        }

        scene::Trajectory toTrajectory(const og::PathGeometric &path, int dof)
        {
            scene::Trajectory trajectory;
            for (std::size_t k = 0; k < path.getStateCount(); ++k)
            {
                const double t = ompl_st::SpaceTimeStateSpace::getStateTime(path.getState(k));
                if (!trajectory.times.empty() && t <= trajectory.times.back())
                    continue;  // a zero-duration step (a duplicate): keep the first
                trajectory.times.push_back(t);
                trajectory.positions.push_back(configurationOf(path.getState(k), dof));
            }
            return trajectory;
        }

        /** The dense re-check of SegmentPlanner::trajectoryValid on one scene (the planner's or
            a copy of it for another thread), an interval between two checked times at a time. */
        class DenseCheck
        {
        public:
            DenseCheck(scene::Scene &scene, const PlannerOptions &options, std::size_t r,
                       const scene::Trajectory &trajectory)
              : scene_(scene), options_(options), r_(r), trajectory_(trajectory), othersMotion_(scene.numRobots(), 0.0)
            {
                for (std::size_t k = 0; k < scene_.numRobots(); ++k)
                    if (k != r_)
                        all_.push_back(k);
            }

            /** The first time in [times[i], times[i + 1]] (at times[i] for the last one) at which
                robot r touches something; nothing when it touches nothing there. */
            std::optional<double> contactIn(const std::vector<double> &times, std::size_t i)
            {
                // Between the checked times nothing may be stepped over (tracker issue 29): at each
                // checked time a, every body pair of robot r (with its part) closer than what could
                // move until the next checked time is measured, and the check moves on to the largest
                // b such that, for each such pair, the two bodies together move less than its distance
                // minus the clearance in [a, b] (Scene::motionBound, timelineMotion: sum_j rho_j |dq_j|;
                // a static body or resting part does not move, a link of another robot or a part it
                // carries moves with that robot, and robot r's own pairs twice its motion): conservative
                // advancement. b never leaves a's bucket of the proximity culling, whose kept robots are
                // the only others that can come near.
                double a = times[i];
                const double end = i + 1 < times.size() ? times[i + 1] : a;
                while (true)
                {
                    scene::interpolate(trajectory_, a, qa_);
                    // (a / h may round down to the bucket before the one a starts.)
                    const double h = scene::Scene::kSweptBucket;
                    double bucketEnd = (std::floor(a / h) + 1.0) * h;
                    const bool sameBucket = bucketEnd > a;  // else the culling's bucket ends at a: trust it not
                    if (!sameBucket)
                        bucketEnd += h;
                    double b = std::min(end, bucketEnd);
                    // How far to look: what robot r and any other robot could move until b.
                    const double others = b > a ? motionsUntil(a, b, all_) : 0.0;
                    const double reach =
                        options_.search.clearance + (b > a ? 2.0 * selfMotion_ + others : 0.0) + kSlack;
                    // Most times nothing is that close: one boolean query certifies [a, b].
                    if (!scene_.robotInCollisionAt(r_, qa_, a, reach))
                    {
                        if (b >= end)
                            break;
                        a = b;
                        continue;
                    }
                    const std::vector<scene::DistanceResult> pairs =
                        scene_.robotDistancesAt(r_, qa_, a, reach, sameBucket ? &near_ : nullptr);
                    const std::vector<std::size_t> &movers = sameBucket ? near_ : all_;
                    close_.clear();
                    for (const scene::DistanceResult &pair : pairs)
                    {
                        if (pair.distance < options_.search.clearance)
                            return a;
                        const int moverA = scene_.bodyMover(pair.bodyA), moverB = scene_.bodyMover(pair.bodyB);
                        close_.push_back(
                            {pair.distance, moverA == static_cast<int>(r_) && moverB == static_cast<int>(r_)
                                                ? static_cast<int>(r_)
                                            : moverB == static_cast<int>(r_) ? moverA
                                                                             : moverB});
                    }
                    if (b > a && !close_.empty())
                    {
                        const auto certified = [&](double until) {
                            motionsUntil(a, until, movers);
                            for (const Close &c : close_)
                            {
                                const double m = c.mover == static_cast<int>(r_) ? 2.0 * selfMotion_
                                                 : c.mover >= 0
                                                     ? selfMotion_ + othersMotion_[static_cast<std::size_t>(c.mover)]
                                                     : selfMotion_;
                                if (m > std::max(c.distance - options_.search.clearance - kSlack, kMinMotion))
                                    return false;
                            }
                            return true;
                        };
                        if (!certified(b))
                        {
                            double lo = a, hi = b;
                            for (int k = 0; k < 40 && hi - lo > 1e-9; ++k)
                            {
                                const double mid = 0.5 * (lo + hi);
                                (certified(mid) ? lo : hi) = mid;
                            }
                            b = lo > a ? lo : a + 1e-9;
                        }
                    }
                    if (b >= end)
                        break;
                    a = b;
                }
                return std::nullopt;
            }

        private:
            static constexpr double kSlack = 1e-4;      // m, accuracy of the narrow phase's distances
            static constexpr double kMinMotion = 2e-5;  // m, the shortest advance
            struct Close
            {
                double distance;
                int mover;  // -1: does not move; r: robot r itself; else another robot
            };

            /** The motion bounds over [a, b]: robot r's (selfMotion_) and those of \a robots
                (othersMotion_); returns the largest of the latter. */
            double motionsUntil(double a, double b, const std::vector<std::size_t> &robots)
            {
                scene::interpolate(trajectory_, b, qb_);
                selfMotion_ = scene_.motionBound(r_, qa_, qb_);
                double most = 0.0;
                for (std::size_t k : robots)
                    most = std::max(most, othersMotion_[k] = scene_.timelineMotion(k, a, b));
                return most;
            }

            scene::Scene &scene_;
            const PlannerOptions &options_;
            std::size_t r_;
            const scene::Trajectory &trajectory_;
            Eigen::VectorXd qa_, qb_;
            std::vector<std::size_t> near_, all_;
            std::vector<double> othersMotion_;
            double selfMotion_{0.0};
            std::vector<Close> close_;
        };
    }  // namespace

    SegmentPlanner::SegmentPlanner(scene::Scene &scene, const PlannerOptions &options,
                                   std::vector<scene::Scene *> copies, WorkerPool *pool)
      : scene_(scene), options_(options), copies_(std::move(copies)), pool_(pool)
    {
        if (pool_ != nullptr && copies_.size() + 1 < pool_->size())
            throw std::invalid_argument("SegmentPlanner: a pool of " + std::to_string(pool_->size()) +
                                        " workers needs " + std::to_string(pool_->size() - 1) + " copies of the scene");
    }

    void SegmentPlanner::syncCopies()
    {
        for (scene::Scene *copy : copies_)
            copy->syncFrom(scene_);
    }

    template <typename MakeCheck>
    std::size_t SegmentPlanner::firstFailingInterval(std::size_t n, const MakeCheck &makeCheck)
    {
        if (!parallel() || n < kMinParallelIntervals)
        {
            auto fails = makeCheck(scene_);
            for (std::size_t i = 0; i < n; ++i)
                if (fails(i))
                    return i;
            return n;
        }
        syncCopies();
        std::atomic<std::size_t> next{0};
        std::atomic<std::size_t> first{n};
        pool_->run([&](unsigned int w) {
            auto fails = makeCheck(workerScene(w));
            while (true)
            {
                const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
                if (i >= n || i > first.load(std::memory_order_relaxed))
                    return;
                if (fails(i))
                {
                    std::size_t seen = first.load(std::memory_order_relaxed);
                    while (i < seen && !first.compare_exchange_weak(seen, i, std::memory_order_relaxed))
                    {}
                    return;
                }
            }
        });
        return first.load();
    }

    double SegmentPlanner::minTravelTime(std::size_t r, const Eigen::VectorXd &a, const Eigen::VectorXd &b) const
    {
        const Eigen::VectorXd &vmax = scene_.robot(r).model().velocityLimits();
        return ((b - a).cwiseAbs().array() / vmax.array()).maxCoeff();
    }

    double SegmentPlanner::gridStep() const
    {
        return options_.validation.timeStep > 0.0 ? options_.validation.timeStep : options_.search.timeResolution;
    }

    bool SegmentPlanner::holdClear(std::size_t r, std::string *why)
    {
        const scene::Timeline &timeline = scene_.timeline();
        scene::Trajectory held;
        held.times = {timeline.plannedUntil(r)};
        held.positions = {timeline.robotConfigurationAt(r, held.times.front())};
        return trajectoryValid(r, held, why, true);
    }

    std::vector<double> SegmentPlanner::checkedTimes(std::size_t r, const scene::Trajectory &trajectory,
                                                     bool checkHold) const
    {
        // The times checked: a fine sampling of every piece (half the planner's resolutions) and
        // every point of the validator's time grid, so the independent validator (same geometry,
        // its own sampling) cannot find a collision at a time this check skipped.
        std::vector<double> times;
        const double dtMax = options_.search.timeResolution * 0.5;
        for (std::size_t k = 0; k + 1 < trajectory.times.size(); ++k)
        {
            const Eigen::VectorXd &a = trajectory.positions[k];
            const Eigen::VectorXd &b = trajectory.positions[k + 1];
            const double dt = trajectory.times[k + 1] - trajectory.times[k];
            const double steps =
                std::max({1.0, std::ceil(dt / dtMax),
                          std::ceil((b - a).cwiseAbs().maxCoeff() / (0.5 * options_.search.collisionResolution))});
            const int n = static_cast<int>(std::min(steps, 1e6));
            for (int i = (k == 0 ? 0 : 1); i <= n; ++i)
                times.push_back(trajectory.times[k] + dt * static_cast<double>(i) / n);
        }
        const double grid = options_.validation.timeStep;
        if (grid > 0.0 && !trajectory.times.empty())
            for (double t = std::ceil(trajectory.times.front() / grid) * grid; t < trajectory.times.back(); t += grid)
                times.push_back(t);
        // After its last point the robot holds still (Eq. 2) — possibly where motion planned
        // earlier for a later time passes (robots are planned up to different times T_r): the
        // held configuration must stay clear of everything already committed after it.
        if (checkHold && !trajectory.times.empty() && committedHorizon() > trajectory.times.back())
            addHoldTimes(trajectory.times.back(), times);
        // Where other robots' motions kink (their waypoints) and parts change phase: the validator
        // samples there too, and a pass-by between two samples of ours may be closest there.
        if (!times.empty())
            addCommittedKnots(trajectory.times.front(), *std::max_element(times.begin(), times.end()), r, times);
        std::sort(times.begin(), times.end());
        times.erase(std::unique(times.begin(), times.end()), times.end());
        return times;
    }

    bool SegmentPlanner::trajectoryValid(std::size_t r, const scene::Trajectory &trajectory, std::string *why,
                                         bool checkHold)
    {
        const std::vector<double> times = checkedTimes(r, trajectory, checkHold);
        // The contact reported is the one a pass in order finds first.
        std::vector<double> contactAt(times.size(), 0.0);  // per interval, its contact's time
        const std::size_t first = firstFailingInterval(times.size(), [&](scene::Scene &s) {
            return [&contactAt, &times, check = DenseCheck(s, options_, r, trajectory)](std::size_t i) mutable {
                const std::optional<double> t = check.contactIn(times, i);
                if (t)
                    contactAt[i] = *t;
                return t.has_value();
            };
        });
        std::optional<double> contact;
        if (first < times.size())
            contact = contactAt[first];
        if (!contact)
            return true;
        if (why != nullptr)
        {
            Eigen::VectorXd q;
            scene::interpolate(trajectory, *contact, q);
            const auto pairs = scene_.robotCollisionsAt(r, q, *contact, options_.search.clearance);
            *why = "collision at t = " + std::to_string(*contact);
            if (!pairs.empty())
                *why += " between '" + scene_.world().bodyName(pairs.front().a) + "' and '" +
                        scene_.world().bodyName(pairs.front().b) + "'";
        }
        return false;
    }

    double SegmentPlanner::holdClearUntil(std::size_t r, const Eigen::VectorXd &q, double tFrom, double tUntil)
    {
        const double step = gridStep();
        const double end = std::min(tUntil, committedHorizon() + step);
        for (double t = tFrom; t <= end; t += step)
            if (holdRunInto(r, q, t, std::min(t + step, end)))
                return t;
        return std::numeric_limits<double>::infinity();
    }

    double SegmentPlanner::holdTimeStep() const
    {
        return options_.validation.timeStep > 0.0 ? options_.validation.timeStep : 0.5 * options_.search.timeResolution;
    }

    void SegmentPlanner::addHoldTimes(double tFrom, std::vector<double> &times) const
    {
        const double step = holdTimeStep();
        const double end = committedHorizon() + step;
        for (double t = std::ceil(tFrom / step) * step; t <= end; t += step)
            times.push_back(t);
    }

    double SegmentPlanner::holdClearFrom(std::size_t r, const Eigen::VectorXd &q, double tFrom, std::string *why)
    {
        // Blocked after everything committed: blocked for good.
        if (!restsClear(r, q, why))
            return std::numeric_limits<double>::infinity();
        // The times trajectoryValid() samples a hold at (its grid and the committed knots after
        // the arrival), scanned from the latest back: the first contact found is the last one.
        std::vector<double> times;
        addHoldTimes(tFrom, times);
        addCommittedKnots(tFrom, committedHorizon() + holdTimeStep(), r, times);
        std::sort(times.begin(), times.end());
        times.erase(std::unique(times.begin(), times.end()), times.end());
        for (std::size_t i = times.size(); i-- > 0;)
            if (holdRunInto(r, q, times[i], i + 1 < times.size() ? times[i + 1] : times[i]))
                // Any arrival after the interval that may hold the contact: from the next
                // checked time on the hold is certified clear (trajectoryValid's criterion).
                return i + 1 < times.size() ? times[i + 1] : times[i] + 1e-6;
        return tFrom;
    }

    SegmentPlanner::PairsOver SegmentPlanner::pairsOver(const scene::Scene &scene,
                                                        const std::vector<scene::DistanceResult> &pairs,
                                                        const std::vector<double> &motion, int self) const
    {
        PairsOver verdict = PairsOver::Clear;
        for (const scene::DistanceResult &pair : pairs)
        {
            if (pair.distance < options_.search.clearance)
                return PairsOver::Touching;
            const int a = scene.bodyMover(pair.bodyA), b = scene.bodyMover(pair.bodyB);
            const int mover = a == self ? b : a;
            if (mover >= 0 && mover != self &&
                motion[static_cast<std::size_t>(mover)] > pair.distance - options_.search.clearance - kHoldSlack)
                verdict = PairsOver::Unsure;
        }
        return verdict;
    }

    bool SegmentPlanner::holdRunInto(std::size_t r, const Eigen::VectorXd &q, double t0, double t1)
    {
        // Robot r holds still: only other robots (and what they carry) move; a pair with one of
        // them is clear over [t0, t1] if its distance at t0 exceeds what that robot moves
        // (conservative advancement, as in trajectoryValid).
        double others = 0.0;
        std::vector<double> motion(scene_.numRobots(), 0.0);
        if (t1 > t0)
            for (std::size_t k = 0; k < scene_.numRobots(); ++k)
                if (k != r)
                    others = std::max(others, motion[k] = scene_.timelineMotion(k, t0, t1));
        if (others == 0.0)
            return scene_.robotInCollisionAt(r, q, t0, options_.search.clearance);
        const double reach = options_.search.clearance + others + kHoldSlack;
        if (!scene_.robotInCollisionAt(r, q, t0, reach))
            return false;
        return pairsOver(scene_.robotDistancesAt(r, q, t0, reach), motion, static_cast<int>(r)) != PairsOver::Clear;
    }

    void SegmentPlanner::addCommittedKnots(double from, double to, std::size_t except, std::vector<double> &times) const
    {
        const scene::Timeline &timeline = scene_.timeline();
        for (std::size_t k = 0; k < timeline.numRobots(); ++k)
        {
            if (k == except)
                continue;
            const std::vector<double> &knots = timeline.robotTimes(k);
            for (auto it = std::lower_bound(knots.begin(), knots.end(), from); it != knots.end() && *it <= to; ++it)
                times.push_back(*it);
        }
        for (std::size_t p = 0; p < timeline.numParts(); ++p)
            for (const scene::PartPhase &phase : timeline.partPhases(p))
                if (phase.start >= from && phase.start <= to)
                    times.push_back(phase.start);
    }

    std::string SegmentPlanner::describeContact(const scene::CollisionPair &pair) const
    {
        return "'" + scene_.world().bodyName(pair.a) + "' touches '" + scene_.world().bodyName(pair.b) + "'";
    }

    bool SegmentPlanner::sceneClearAt(const std::vector<double> &times, std::string *why)
    {
        const scene::Timeline &timeline = scene_.timeline();
        Eigen::VectorXd q;
        for (const double t : times)
            for (std::size_t k = 0; k < timeline.numRobots(); ++k)
            {
                timeline.robotConfigurationAt(k, t, q);
                if (!scene_.robotInCollisionAt(k, q, t, 0.0))
                    continue;
                if (why != nullptr)
                {
                    const auto pairs = scene_.robotCollisionsAt(k, q, t, 0.0);
                    *why = "at t = " + std::to_string(t) + " s";
                    if (!pairs.empty())
                        *why += " " + describeContact(pairs.front());
                }
                return false;
            }
        return true;
    }

    bool SegmentPlanner::restsClear(std::size_t r, const Eigen::VectorXd &q, std::string *why)
    {
        const double step = gridStep();
        const double t = std::max(committedHorizon(), scene_.timeline().plannedUntil(r)) + step;
        const auto pairs = scene_.robotCollisionsAt(r, q, t, options_.search.clearance);
        if (!pairs.empty() && why != nullptr)
            *why = describeContact(pairs.front());
        return pairs.empty();
    }

    double SegmentPlanner::committedHorizon() const
    {
        const scene::Timeline &timeline = scene_.timeline();
        double horizon = 0.0;
        for (std::size_t r = 0; r < timeline.numRobots(); ++r)
            horizon = std::max(horizon, timeline.plannedUntil(r));
        for (std::size_t p = 0; p < timeline.numParts(); ++p)
            horizon = std::max(horizon, timeline.partPlannedUntil(p));
        return horizon;
    }

    bool SegmentPlanner::partRestsClear(std::size_t part, double tFrom)
    {
        const double horizon = committedHorizon();
        const double step = gridStep();
        std::vector<double> times;
        for (double t = std::ceil(tFrom / step) * step; t <= horizon + step; t += step)
            times.push_back(t);
        addCommittedKnots(tFrom, horizon + step, scene_.timeline().numRobots(), times);
        std::sort(times.begin(), times.end());
        times.erase(std::unique(times.begin(), times.end()), times.end());
        // Certified between the samples as the validator is: over [t, t'] a pair is clear when
        // its distance at t exceeds what its moving side can move by t' (conservative
        // advancement); where the bound is not enough the interval is halved, down to kFinest
        // (a neighbour sliding into its designed contact beside the part is certified so, not
        // rejected). Sampling alone let a wrist pulled away from the part below graze the part
        // just laid on it (tower m = 15 seed 1: 1 um at t = 12.732 s, between two samples,
        // rejected by the validator).
        constexpr double kFinest = 1e-4;
        const double clearance = options_.search.clearance;
        // One interval [times[i], times[i + 1]] (a point check at the last time) in scene s.
        struct RestCheck
        {
            const SegmentPlanner &planner;
            scene::Scene &s;
            scene::GroupId group;
            double clearance;
            std::vector<double> motion;
            bool clearOver(double t0, double t1)
            {
                double most = 0.0;
                for (std::size_t k = 0; k < s.numRobots(); ++k)
                    most = std::max(most, motion[k] = t1 > t0 ? s.timelineMotion(k, t0, t1) : 0.0);
                s.setTime(t0);
                if (!s.world().inCollision(group, clearance + most + kHoldSlack))
                    return true;
                // The part rests (its mover is -1): only the others' motion counts.
                const PairsOver verdict =
                    planner.pairsOver(s, s.world().distancesBelow(group, clearance + most + kHoldSlack), motion, -1);
                if (verdict != PairsOver::Unsure)
                    return verdict == PairsOver::Clear;
                if (t1 - t0 <= kFinest)
                    return false;
                const double tMid = 0.5 * (t0 + t1);
                return clearOver(t0, tMid) && clearOver(tMid, t1);
            }
            bool interval(const std::vector<double> &times, std::size_t i)
            {
                return clearOver(times[i], i + 1 < times.size() ? times[i + 1] : times[i]);
            }
        };
        const auto checkIn = [&](scene::Scene &s) {
            return RestCheck{*this, s, s.partGroup(part), clearance, std::vector<double>(s.numRobots(), 0.0)};
        };
        return firstFailingInterval(times.size(), [&](scene::Scene &s) {
                   return [&times, check = checkIn(s)](std::size_t i) mutable { return !check.interval(times, i); };
               }) == times.size();
    }

    GoalClearance SegmentPlanner::goalClearFrom(std::size_t part, const Eigen::Isometry3d &X_goal, double tFrom,
                                                const std::vector<std::size_t> &movers, double step)
    {
        scene::CollisionWorld &world = scene_.world();
        const scene::BodyId body = scene_.partBody(part);
        const scene::GroupId group = scene_.partGroup(part);
        // Poses the world at t with the part at its goal and the movers out; only the part's
        // pose is changed by hand, and it is put back, so the scene's pose cache stays true.
        const auto blockedAt = [&](double t, std::vector<std::size_t> *who) {
            scene_.setTime(t);
            const Eigen::Isometry3d X_timeline = world.bodyPose(body);
            for (std::size_t m : movers)
                world.setGroupEnabled(scene_.robotGroup(m).group(), false);
            world.setBodyPose(body, X_goal);
            bool hit = world.inCollision(group, options_.search.clearance);
            if (hit && who != nullptr)
                for (const scene::CollisionPair &pair : world.collidingPairs(group, options_.search.clearance))
                {
                    const scene::BodyId other = world.bodyGroup(pair.a) == group ? pair.b : pair.a;
                    for (std::size_t r = 0; r < scene_.numRobots(); ++r)
                        if (world.bodyGroup(other) == scene_.robotGroup(r).group() &&
                            std::find(who->begin(), who->end(), r) == who->end())
                            who->push_back(r);
                }
            for (std::size_t m : movers)
                world.setGroupEnabled(scene_.robotGroup(m).group(), true);
            world.setBodyPose(body, X_timeline);
            return hit;
        };
        GoalClearance clearance;
        const double horizon = std::max(committedHorizon(), tFrom);
        // After the horizon everything holds still: blocked then is blocked for good.
        if (blockedAt(horizon + step, &clearance.blockers))
        {
            clearance.from = std::numeric_limits<double>::infinity();
            return clearance;
        }
        clearance.blockers.clear();
        // Search back from the horizon for the last blocked time.
        clearance.from = tFrom;
        for (double t = horizon; t >= tFrom; t -= step)
            if (blockedAt(t, nullptr))
            {
                clearance.from = t + step;
                break;
            }
        return clearance;
    }

    SegmentResult SegmentPlanner::plan(std::size_t r, const Eigen::VectorXd &q_start, double t_start,
                                       const SegmentGoal &goalAsked, std::uint32_t seed, const double &keyframeSeconds,
                                       const std::function<bool()> &stop)
    {
        SegmentGoal goal = goalAsked;
        if (goal.configuration && goal.checkHold)
        {
            // A place to stay (a move's end): arriving while committed motion still passes
            // through it fails the dense re-check of the hold after the search has succeeded
            // (measured at wall m = 10 seed 1: 30 of 37 failed moves, each a whole search).
            // Arrivals before the last such contact are no solution: the window starts after
            // it, and a goal blocked for good fails at once.
            std::string why;
            const double from = holdClearFrom(r, *goal.configuration, std::max(goal.tLo, t_start), &why);
            SegmentResult result;
            if (!std::isfinite(from))
            {
                result.failure = "the goal configuration is blocked for good (" + why + ")";
                return result;
            }
            const double earliest = t_start + minTravelTime(r, q_start, *goal.configuration);
            if (from > goal.tHi || from > earliest + goal.maxHoldWait)
            {
                result.failure = "the goal configuration is run into until t = " + std::to_string(from) +
                                 (from > goal.tHi ? ", after the goal window" : ", too long a wait there");
                return result;
            }
            goal.tLo = std::max(goal.tLo, from);
        }
        // The searches tried in turn, each with a share of the iteration budget and a seed of
        // its own: RRT run times are heavy-tailed, so restarts beat one long run.
        struct Search
        {
            double tFrom;
            double share;
        };
        std::vector<Search> searches;
        // A goal window that opens long after the robot is free (the part below is placed
        // later; a handover partner comes later) means waiting. Waiting where the robot is,
        // when that is clear, and searching only the last waitLead seconds spares the
        // space-time search a long stretch of time among moving robots.
        if (options_.search.waitLead > 0.0 && goal.tLo - t_start > options_.search.waitLead)
        {
            // Wait until the lead time, or until shortly before something would come too close.
            const double t_lead = goal.tLo - options_.search.waitLead;
            const double t_go = std::min(t_lead, holdClearUntil(r, q_start, t_start, t_lead + 0.5) - 0.5);
            scene::Trajectory wait;
            wait.times = {t_start, t_go};
            wait.positions = {q_start, q_start};
            if (t_go - t_start > 1.0 && trajectoryValid(r, wait, nullptr, false))
                searches.push_back({t_go, 0.25});
        }
        searches.push_back({t_start, 0.25});
        searches.push_back({t_start, 0.5});

        const unsigned int budget =
            goal.iterationBudget > 0 ? goal.iterationBudget : options_.budgets.segmentIterations;
        SegmentStats spent;
        SegmentResult result;
        for (std::size_t k = 0; k < searches.size(); ++k)
        {
            if (k > 0 && stop())
                break;
            SegmentGoal attempt = goal;
            attempt.iterationBudget = std::max(100u, static_cast<unsigned int>(searches[k].share * budget));
            const std::uint32_t searchSeed = seed ^ (static_cast<std::uint32_t>(k) * 0x5bd1e995u);
            result = planFrom(r, q_start, searches[k].tFrom, attempt, searchSeed, keyframeSeconds, stop);
            if (result.ok && searches[k].tFrom > t_start)
            {
                result.trajectory.times.insert(result.trajectory.times.begin(), t_start);
                result.trajectory.positions.insert(result.trajectory.positions.begin(), q_start);
            }
            result.stats.pathSeconds += spent.pathSeconds;
            result.stats.postSeconds += spent.postSeconds;
            result.stats.iterations += spent.iterations;
            if (result.ok)
                break;
            spent = result.stats;
        }
        return result;
    }

    WindowedJointSampler::WindowedJointSampler(const ob::StateSpace *space, unsigned int joint, double lo, double hi)
      : ob::StateSampler(space), joint_(joint), lo_(lo), hi_(hi)
    {
        const auto *real = dynamic_cast<const ob::RealVectorStateSpace *>(space);
        if (real == nullptr || joint >= real->getDimension() || !(lo <= hi))
            throw std::invalid_argument(
                "WindowedJointSampler: needs a RealVectorStateSpace, a joint of it and lo <= hi");
    }

    void WindowedJointSampler::sampleUniform(ob::State *state)
    {
        const ob::RealVectorBounds &b = space_->as<ob::RealVectorStateSpace>()->getBounds();
        double *x = state->as<ob::RealVectorStateSpace::StateType>()->values;
        for (std::size_t i = 0; i < b.low.size(); ++i)
            x[i] = i == joint_ ? rng_.uniformReal(lo_, hi_) : rng_.uniformReal(b.low[i], b.high[i]);
    }

    void WindowedJointSampler::sampleUniformNear(ob::State *state, const ob::State *near, double distance)
    {
        const ob::RealVectorBounds &b = space_->as<ob::RealVectorStateSpace>()->getBounds();
        double *x = state->as<ob::RealVectorStateSpace::StateType>()->values;
        const double *c = near->as<ob::RealVectorStateSpace::StateType>()->values;
        for (std::size_t i = 0; i < b.low.size(); ++i)
            x[i] = rng_.uniformReal(std::max(b.low[i], c[i] - distance), std::min(b.high[i], c[i] + distance));
    }

    void WindowedJointSampler::sampleGaussian(ob::State *state, const ob::State *mean, double stdDev)
    {
        const ob::RealVectorBounds &b = space_->as<ob::RealVectorStateSpace>()->getBounds();
        double *x = state->as<ob::RealVectorStateSpace::StateType>()->values;
        const double *c = mean->as<ob::RealVectorStateSpace::StateType>()->values;
        for (std::size_t i = 0; i < b.low.size(); ++i)
            x[i] = std::clamp(rng_.gaussian(c[i], stdDev), b.low[i], b.high[i]);
    }

    SearchSpace SegmentPlanner::makeSearchSpace(std::size_t r, const Eigen::VectorXd &q_start, double t_start,
                                                const SegmentGoal &goal)
    {
        const scene::RobotModel &model = scene_.robot(r).model();
        const int dof = model.dof();
        SearchSpace made;

        // Joint bounds: the model's limits; base translations only over the region where the
        // robot works in this segment (its start and the goal's work points, plus a margin), so
        // the uniform samples of the RRT do not spread over the whole +-10 m of the base joints.
        auto joints = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned int>(dof));
        ob::RealVectorBounds bounds(static_cast<unsigned int>(dof));
        const Eigen::Isometry3d X_base_world = scene_.robot(r).basePose().inverse();
        Eigen::Vector3d lo = X_base_world * (scene_.robot(r).basePose().translation()), hi = lo;
        for (const Eigen::Vector3d &p : goal.workPoints)
        {
            const Eigen::Vector3d pb = X_base_world * p;
            lo = lo.cwiseMin(pb);
            hi = hi.cwiseMax(pb);
        }
        const BaseJoints base = baseJoints(model);
        for (int i = 0; i < dof; ++i)
        {
            double l = model.lowerLimits()[i], u = model.upperLimits()[i];
            if (!std::isfinite(l) || !std::isfinite(u))
            {
                // A continuous joint: planners produce unwrapped values (Timeline), so any value
                // within two turns of the start is allowed.
                l = q_start[i] - 4.0 * M_PI;
                u = q_start[i] + 4.0 * M_PI;
            }
            const bool baseX = i == base.x;
            const bool baseY = i == base.y;
            if (baseX || baseY)
            {
                const int axis = baseX ? 0 : 1;
                l = std::max(l, std::min(lo[axis], q_start[i]) - options_.search.baseRegionMargin);
                u = std::min(u, std::max(hi[axis], q_start[i]) + options_.search.baseRegionMargin);
            }
            // The start (and a fixed goal) must stay inside, whatever the region says.
            l = std::min(l, q_start[i]);
            u = std::max(u, q_start[i]);
            if (goal.configuration)
            {
                l = std::min(l, (*goal.configuration)[i]);
                u = std::max(u, (*goal.configuration)[i]);
            }
            if (u - l < 1e-9)
                u = l + 1e-9;
            bounds.setLow(static_cast<unsigned int>(i), l);
            bounds.setHigh(static_cast<unsigned int>(i), u);
        }
        joints->setBounds(bounds);
        if (base.yaw >= 0)
        {
            // Any heading is within half a turn of the start: sample the yaw there (and around a
            // fixed goal's yaw); the bounds stay the joint's, so goals and paths beyond the window
            // remain valid (WindowedJointSampler says why).
            const int yaw = base.yaw;
            const double half = M_PI + options_.search.yawSampleMargin;
            double lo = q_start[yaw] - half, hi = q_start[yaw] + half;
            if (goal.configuration)
            {
                lo = std::min(lo, (*goal.configuration)[yaw] - 0.5);
                hi = std::max(hi, (*goal.configuration)[yaw] + 0.5);
            }
            lo = std::max(lo, bounds.low[static_cast<std::size_t>(yaw)]);
            hi = std::min(hi, bounds.high[static_cast<std::size_t>(yaw)]);
            joints->setStateSamplerAllocator([yaw, lo, hi](const ob::StateSpace *space) {
                return std::make_shared<WindowedJointSampler>(space, static_cast<unsigned int>(yaw), lo, hi);
            });
        }
        joints->setLongestValidSegmentFraction(
            std::min(1.0, options_.search.collisionResolution / std::max(1e-9, joints->getMaximumExtent())));
        std::vector<double> vmax(model.velocityLimits().data(), model.velocityLimits().data() + dof);
        made.space = std::make_shared<ompl_st::SpaceTimeStateSpace>(joints, vmax);
        made.tMax = std::isfinite(goal.tHi) ? goal.tHi : t_start + options_.search.segmentHorizon;
        made.space->setTimeBounds(t_start, std::max(made.tMax, t_start + 1e-6));
        made.si = std::make_shared<ob::SpaceInformation>(made.space);
        // The validity of a state for robot r in scene s: within the joint bounds, and clear.
        const auto checkerIn = [this, r, dof, joints](scene::Scene &s) {
            auto q = std::make_shared<Eigen::VectorXd>(dof);
            return [this, &s, r, dof, q, joints](const ob::State *state) {
                const auto *values =
                    ompl_st::SpaceTimeStateSpace::getSpaceComponent(state)->as<ob::RealVectorStateSpace::StateType>();
                for (int i = 0; i < dof; ++i)
                    (*q)[i] = values->values[i];
                if (!joints->satisfiesBounds(ompl_st::SpaceTimeStateSpace::getSpaceComponent(state)))
                    return false;
                return !s.robotInCollisionAt(r, *q, ompl_st::SpaceTimeStateSpace::getStateTime(state),
                                             options_.search.clearance);
            };
        };
        made.si->setStateValidityChecker(checkerIn(scene_));
        made.si->setup();
        auto validator = std::make_shared<ompl_st::SpaceTimeMotionValidator>(made.si);
        validator->setTimeResolution(options_.search.timeResolution);
        if (parallel())
        {
            ompl_st::SpaceTimeMotionValidator::ParallelChecks checks;
            for (unsigned int w = 0; w < pool_->size(); ++w)
                checks.checkers.push_back(checkerIn(workerScene(w)));
            checks.run = [this](const std::function<void(unsigned int)> &job) {
                syncCopies();
                pool_->run(job);
            };
            checks.minStates = kMinParallelStates;
            validator->setParallelChecks(std::move(checks));
        }
        made.si->setMotionValidator(validator);
        made.si->setup();
        return made;
    }

    std::string SegmentPlanner::endpointFailure(std::size_t r, const ob::SpaceInformationPtr &si,
                                                const Eigen::VectorXd &q_start, double t_start, const SegmentGoal &goal,
                                                ob::ProblemDefinition &pdef)
    {
        ob::State *start = si->allocState();
        toState(q_start, t_start, start);
        if (!si->isValid(start))
        {
            std::string why;
            const auto pairs = scene_.robotCollisionsAt(r, q_start, t_start, options_.search.clearance);
            if (!pairs.empty())
                why = " (" + describeContact(pairs.front()) + ")";
            si->freeState(start);
            return "the start state is in collision" + why;
        }
        pdef.addStartState(start);
        si->freeState(start);
        if (goal.configuration && goal.tHi == goal.tLo)
        {
            // An exact arrival (a handover take): say so at once when the goal itself is blocked.
            const auto pairs = scene_.robotCollisionsAt(r, *goal.configuration, goal.tLo, options_.search.clearance);
            if (!pairs.empty() || !scene_.robot(r).model().withinLimits(*goal.configuration, 1e-9))
            {
                std::string failure = "the goal configuration is invalid at t = " + std::to_string(goal.tLo);
                if (!pairs.empty())
                    failure += " (" + describeContact(pairs.front()) + ")";
                return failure;
            }
        }
        return {};
    }

    std::shared_ptr<ompl_st::TimedGoal> SegmentPlanner::makeTimedGoal(const ob::SpaceInformationPtr &si,
                                                                      const SegmentGoal &goal, double tMax,
                                                                      int dof) const
    {
        auto timedGoal = std::make_shared<ompl_st::TimedGoal>(si);
        timedGoal->setTimeWindow(goal.tLo, goal.tHi);
        timedGoal->setSamplingHorizon(tMax);
        if (goal.configuration)
            timedGoal->addConfiguration(
                ompl_st::Configuration(goal.configuration->data(), goal.configuration->data() + dof));
        if (goal.sampler)
        {
            auto sampler = goal.sampler;
            timedGoal->setSampler([sampler](double t) -> std::optional<ompl_st::Configuration> {
                auto qg = sampler(t);
                if (!qg)
                    return std::nullopt;
                return ompl_st::Configuration(qg->data(), qg->data() + qg->size());
            });
        }
        return timedGoal;
    }

    void SegmentPlanner::configureSearch(ompl_st::STRRT &planner, const ob::SpaceInformationPtr &si,
                                         const ob::ProblemDefinitionPtr &pdef, std::uint32_t seed) const
    {
        planner.setSeed(seed);
        // ompl_st's batch schedule and path certification as they were before its issue 28 (whose
        // new defaults would change these plans): tamp re-checks every found path densely itself
        // (trajectoryValid) and validates every plan, and its measured results use these. Early
        // goal times only on request (SearchOptions::earlyGoalTimes).
        planner.setInitialTimeBoundFactor(1.2);
        planner.setTimeBoundGrowth(1.2);
        planner.setBatchSize(32);
        planner.setBatchTreeFactor(0.0);
        planner.setSampleEarlyTimes(options_.search.earlyGoalTimes);
        planner.setCertificationFactor(1);
        planner.setTimeClearance(0.0);
        planner.setShortcutSolutions(false);
        planner.setRefinedRetiming(false);
        planner.setProblemDefinition(pdef);
        planner.setup();
        // rangeScale is a multiple of STRRT's default range before its issue 28 (0.2 x the
        // extent at full speed; now 0.06), spelled out as STRRT::setup() computed it.
        const auto *stSpace = si->getStateSpace()->as<ompl_st::SpaceTimeStateSpace>();
        const double extent = stSpace->getMaximumExtent();
        const double lambda = stSpace->getLambda();
        planner.setRange(options_.search.rangeScale * (0.2 * extent * (lambda + (1.0 - lambda) / stSpace->getVMax())));
    }

    SegmentResult SegmentPlanner::planFrom(std::size_t r, const Eigen::VectorXd &q_start, double t_start,
                                           const SegmentGoal &goal, std::uint32_t seed, const double &keyframeSeconds,
                                           const std::function<bool()> &stop)
    {
        SegmentResult result;
        if (goal.tHi < t_start)
        {
            result.failure = "the goal window ends before the robot is free";
            return result;
        }
        const SearchSpace made = makeSearchSpace(r, q_start, t_start, goal);
        const ob::SpaceInformationPtr &si = made.si;

        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        result.failure = endpointFailure(r, si, q_start, t_start, goal, *pdef);
        if (!result.failure.empty())
            return result;
        const auto timedGoal = makeTimedGoal(si, goal, made.tMax, scene_.robot(r).model().dof());
        pdef->setGoal(timedGoal);

        ompl_st::STRRT planner(si);
        configureSearch(planner, si, pdef, seed);
        const unsigned long budget =
            goal.iterationBudget > 0 ? goal.iterationBudget : options_.budgets.segmentIterations;
        // Anytime (STRRT's optimize mode): after the first solution, keep searching for an
        // earlier arrival for a share of the iterations the first one took (at least 50), since
        // a late arrival delays everything that waits for this switch.
        const double improve = goal.arrivalImprovement.value_or(options_.search.arrivalImprovement);
        planner.setOptimize(improve > 0.0);
        unsigned long firstSolutionAt = 0;
        bool hemmedIn = false;
        bool noGoal = false;  // hemmed in with no valid goal sample either
        // Whether holding still at the start is run into soon (escaping then needs a quick move
        // in the right direction, which the search may never find); asked only of a start tree
        // that has not grown, once.
        std::optional<bool> runIntoSoon;
        const ob::PlannerTerminationCondition ptc([&, budget, improve] {
            const unsigned long it = planner.getIterations();
            if (it >= budget || stop())
                return true;
            // No motion at all from the start in this many iterations while something committed
            // runs into the robot where it stands: it cannot get away (measured at wall m = 10: a
            // robot hit 0.5 s after its start by another's base; two searches spent 15k
            // iterations with a start tree of one vertex). More iterations do not change that.
            if (it >= kHemmedInIterations && planner.getStartTreeSize() <= 1)
            {
                // Nor can it get anywhere: no goal sample was valid either (measured with places
                // from above at wall m = 10: 51 such searches ran their whole budget, 204k of 621k
                // iterations; robots around the start and at the goal, holding still).
                if (planner.getGoalTreeSize() == 0)
                {
                    hemmedIn = true;
                    noGoal = true;
                    return true;
                }
                if (!runIntoSoon)
                    runIntoSoon =
                        holdClearUntil(r, q_start, t_start, t_start + kRunIntoWithin) <= t_start + kRunIntoWithin;
                if (*runIntoSoon)
                {
                    hemmedIn = true;
                    return true;
                }
            }
            if (improve > 0.0 && std::isfinite(planner.getBestArrivalTime()))
            {
                if (firstSolutionAt == 0)
                    firstSolutionAt = std::max(1ul, it);
                return static_cast<double>(it - firstSolutionAt) >=
                       std::max(50.0, improve * static_cast<double>(firstSolutionAt));
            }
            return false;
        });
        const auto t0 = Clock::now();
        const double keyframeBefore = keyframeSeconds;
        const ob::PlannerStatus status = planner.solve(ptc);
        result.stats.pathSeconds = std::max(0.0, secondsSince(t0) - (keyframeSeconds - keyframeBefore));
        result.stats.iterations = static_cast<long>(planner.getIterations());
        if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution())
        {
            result.failure = hemmedIn ? "hemmed in at the start: no valid motion from it" +
                                            std::string(noGoal ? " and no valid goal" : "") + " in " +
                                            std::to_string(planner.getIterations()) + " iterations"
                                      : "no path within " + std::to_string(planner.getIterations()) + " iterations";
            return result;
        }
        const og::PathGeometric found(*pdef->getSolutionPath()->as<og::PathGeometric>());
        const auto inWindow = [&](const ob::State *state) {
            return timedGoal->isTimeInWindow(ompl_st::SpaceTimeStateSpace::getStateTime(state));
        };
        postProcess(r, si, found, q_start, t_start, goal, inWindow, seed, result);
        return result;
    }

    namespace
    {
        /** For the life of a dense re-check: the tool-part tolerance of a FreeTool only near the
            grasp (scene::CollisionWorld's posed contact tolerance), then back to anywhere. */
        class GraspWindow
        {
        public:
            GraspWindow(scene::Scene &scene, std::size_t r, const FreeTool &free, const Eigen::VectorXd &qGrasp,
                        double tGrasp)
              : world_(scene.world())
              , tool_(scene.robotGroup(r).linkBody(scene.endEffector(r).link))
              , part_(scene.partBody(free.part))
              , tolerance_(free.tolerance)
            {
                if (!tool_.valid() || !part_.valid())
                    return;
                scene::ContactPose at;
                at.X_world_a = scene.toolPose(r, qGrasp) * scene.endEffector(r).X_link_tool.inverse();
                at.withB = true;
                at.X_world_b = scene.timeline().partPoseAt(free.part, tGrasp);
                world_.setContactTolerance(tool_, part_, tolerance_, {at}, 0.5 * free.reach, 0.5 * free.reachAngle);
                active_ = true;
            }
            ~GraspWindow()
            {
                if (active_)
                    world_.setContactTolerance(tool_, part_, tolerance_);
            }
            GraspWindow(const GraspWindow &) = delete;
            GraspWindow &operator=(const GraspWindow &) = delete;

        private:
            scene::CollisionWorld &world_;
            scene::BodyId tool_, part_;
            double tolerance_;
            bool active_{false};
        };
    }  // namespace

    void SegmentPlanner::postProcess(std::size_t r, const ob::SpaceInformationPtr &si, const og::PathGeometric &found,
                                     const Eigen::VectorXd &q_start, double t_start, const SegmentGoal &goal,
                                     const std::function<bool(const ob::State *)> &inWindow, std::uint32_t seed,
                                     SegmentResult &result)
    {
        const int dof = scene_.robot(r).model().dof();
        const scene::RobotModel &model = scene_.robot(r).model();
        og::PathGeometric path(found);

        // Post-processing (Sec. IV-C): shortcut [63], move the switch to the earliest valid time,
        // drop redundant waypoints, then smooth [64]; every step keeps validity, and the smoothed
        // version replaces the other only if it passes the dense check.
        const auto t1 = Clock::now();
        const Eigen::VectorXd qGoal = configurationOf(path.getState(path.getStateCount() - 1), dof);
        ompl_st::SpaceTimePathSimplifier simplifier(si, seed ^ 0x9e3779b9u);
        if (options_.postProcessing.shortcut)
            simplifier.shortcut(path, 1);
        if (options_.postProcessing.retime && goal.retimable && goal.tHi > goal.tLo)
        {
            // No refined re-check (unlike ompl_st's defaults since its issue 28): the dense re-check
            // below decides. But a state is moved one time step later than the earliest time that
            // passes the search's check: that time is, by construction, just past where the
            // discrete check stops seeing another robot go by, and the dense re-check then finds the
            // two bases touching between the samples (measured 2026-12-24, 7fe2156, wall m = 10
            // seeds 1 and 2: 25 % and 29 % of the segments failed it without the margin, 21 % and
            // 18 % with it; each failure costs the certified re-simplification below).
            ompl_st::SpaceTimePathSimplifier::RetimeOptions retime;
            retime.marginSteps = kRetimeMarginSteps;
            retime.certifyFactor = 1;
            retime.bisectionSteps = 0;
            retime.waits = false;
            simplifier.retimeToEarliestArrival(path, 1, inWindow, retime);
        }
        simplifier.removeRedundantStates(path, 1);
        // The goal configuration must be reached exactly (it is the keyframe of the next switch),
        // from exactly where and when the segment starts.
        const auto pinned = [&](const og::PathGeometric &p) {
            scene::Trajectory trajectory = toTrajectory(p, dof);
            trajectory.positions.back() = qGoal;
            trajectory.positions.front() = q_start;
            trajectory.times.front() = t_start;
            return trajectory;
        };
        result.trajectory = pinned(path);
        std::optional<GraspWindow> graspWindow;
        if (goal.freeTool)
            graspWindow.emplace(scene_, r, *goal.freeTool, goal.freeTool->graspAtEnd ? qGoal : q_start,
                                goal.freeTool->graspAtEnd ? result.trajectory.times.back() : t_start);

        if (!trajectoryValid(r, result.trajectory, &result.failure, goal.checkHold))
        {
            // The planner's motion checks sample each motion (collisionResolution,
            // timeResolution); the dense re-check certifies the motion between its samples. A
            // shortcut or a retiming may have cut through a gap between samples that the search's
            // own path keeps clear of. Simplify again with every shortcut and moved state
            // re-checked kCertifyFactor times finer, and retimed states kept a time step clear of
            // the earliest passing time (ompl_st's certified retiming); only then fall back to the
            // search's own path, whose arrival is often far later (measured at wall m = 10 seed 1:
            // 54 of 224 segments fell back, 43 s of arrival given away in sum).
            og::PathGeometric certified(found);
            ompl_st::SpaceTimePathSimplifier careful(si, seed ^ 0x7f4a7c15u);
            if (options_.postProcessing.shortcut)
                careful.shortcut(certified, 1, 0, kCertifyFactor);
            if (options_.postProcessing.retime && goal.retimable && goal.tHi > goal.tLo)
            {
                ompl_st::SpaceTimePathSimplifier::RetimeOptions retime;
                retime.certifyFactor = kCertifyFactor;
                careful.retimeToEarliestArrival(certified, 1, inWindow, retime);
            }
            careful.removeRedundantStates(certified, 1);
            scene::Trajectory candidate = pinned(certified);
            if (trajectoryValid(r, candidate, nullptr, goal.checkHold))
            {
                result.failure.clear();
                result.trajectory = std::move(candidate);
            }
            else
            {
                scene::Trajectory unsimplified = pinned(found);
                if (!trajectoryValid(r, unsimplified, nullptr, goal.checkHold))
                {
                    result.stats.postSeconds = secondsSince(t1);
                    result.failure = "the path failed its dense re-check: " + result.failure;
                    result.trajectory = {};
                    return;
                }
                result.failure.clear();
                result.trajectory = std::move(unsimplified);
            }
        }
        if (options_.postProcessing.smooth && result.trajectory.times.size() >= 3)
        {
            JointLimits limits;
            limits.lower = model.lowerLimits();
            limits.upper = model.upperLimits();
            limits.maxVelocity = model.velocityLimits();
            TrajectorySmootherOptions smoothing = options_.postProcessing.smoothing;
            smoothing.validationResolution = options_.search.timeResolution;  // trajectoryValid() judges below
            TrajectorySmoother smoother(
                limits,
                [this, r](const Eigen::VectorXd &qs, double t) {
                    return !scene_.robotInCollisionAt(r, qs, t, options_.search.clearance);
                },
                {}, smoothing);
            SmoothingResult smoothed = smoother.smooth(result.trajectory);
            if (smoothed.smoothed && trajectoryValid(r, smoothed.trajectory, nullptr, goal.checkHold))
            {
                result.trajectory = std::move(smoothed.trajectory);
                result.stats.smoothed = true;
            }
        }
        result.stats.postSeconds = secondsSince(t1);
        result.ok = true;
    }
}  // namespace stamp::tamp::detail
