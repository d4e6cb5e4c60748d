// SPDX-License-Identifier: BSD-3-Clause
// Bidirectional space-time RRT: the paper's Algorithm 3 (Sec. IV-C), plus an anytime mode in the
// spirit of ST-RRT* (the paper's ref. [62]): progressive time bounds, conditional sampling,
// pruning and goal-tree rewiring.
#include "ompl_st/STRRT.h"

#include <ompl/base/goals/GoalLazySamples.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/tools/config/SelfConfig.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <functional>
#include <sstream>
#include <unordered_map>

#include "ompl_st/ArrivalTimeObjective.h"
#include "ompl_st/SpaceTimeMotionValidator.h"
#include "ompl_st/SpaceTimePathSimplifier.h"
#include "ompl_st/TimedGoal.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_st
{
    namespace
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();

        // Access to the RNG of an OMPL state sampler, so that a planner seed makes the spatial
        // samples reproducible too. Naming the protected members through a derived class yields
        // pointers-to-member of the base, which may then be applied to any sampler object.
        struct SamplerSeeder : ob::CompoundStateSampler
        {
            static void reseed(ob::StateSampler &sampler, std::uint32_t seed)
            {
                ompl::RNG ob::StateSampler::*rng = &SamplerSeeder::rng_;
                (sampler.*rng).setLocalSeed(seed);
                if (auto *compound = dynamic_cast<ob::CompoundStateSampler *>(&sampler))
                {
                    std::vector<ob::StateSamplerPtr> ob::CompoundStateSampler::*subs = &SamplerSeeder::samplers_;
                    std::uint32_t k = 1;
                    for (auto &sub : compound->*subs)
                        reseed(*sub, seed * 2654435761u + k++);
                }
            }
        };

    }  // namespace

    struct STRRT::Impl
    {
        struct Vertex
        {
            ob::State *state{nullptr};
            Vertex *parent{nullptr};  // start tree: earlier vertex; goal tree: later vertex (towards its root)
            std::vector<Vertex *> children;
            Vertex *root{nullptr};  // goal tree: the goal root this vertex leads to
            bool goalTree{false};
            double time{0.0};
        };

        enum class Growth
        {
            Trapped,
            Advanced,
            Reached
        };

        /** Vertices sorted by time. Nearest queries for the directed Eq. 5 distance scan outwards
            from the query time and stop once (1 - lambda) * |dt| exceeds the best distance found:
            exact, since every finite distance is at least that. */
        struct Tree
        {
            // An ordered multimap: O(log n) insertion (a sorted vector would move O(n) entries per
            // vertex, quadratic over a long anytime run).
            std::multimap<double, Vertex *> byTime;
            std::vector<Vertex *> roots;
            bool goalTree{false};

            void add(Vertex *v) { byTime.emplace(v->time, v); }
            std::size_t size() const { return byTime.size(); }
        };

        explicit Impl(STRRT *owner) : planner(owner) {}

        STRRT *planner;
        const SpaceTimeStateSpace *space{nullptr};
        ob::StateSamplerPtr spatialSampler;
        ompl::RNG rng;

        // Parameters
        double range{0.0};
        double goalBias{0.05};
        // Batch schedule (see updateBounds / batchLength / drawUpper). The first batch reaches twice
        // the earliest arrival's duration, each further one doubles the range and lasts at least
        // as many iterations as the trees have vertices, and samples draw their horizon
        // log-uniformly, so that early times keep their weight while the horizon grows (before:
        // 1.2 / 1.2 / 32 iterations and the bound itself; on a 7-D door open for 8 <= t <= 14 the
        // horizon reached thousands of seconds within 5 s, with 0.5 - 1 % of the samples in the
        // window).
        double timeBoundFactor{2.0};
        double timeBoundGrowth{2.0};
        double timeBoundProbe{1.0};
        unsigned int shortcutCandidates{4};
        double stopSlack{0.01};
        unsigned int batchSize{64};
        double batchTreeFactor{1.0};
        bool sampleEarlyTimes{true};
        // Certification of every reported path (see reportSolution).
        unsigned int certificationFactor{100};
        double timeClearanceSteps{1.0};
        bool shortcutSolutions{true};
        bool refinedRetiming{true};
        std::uint64_t certificationRejections{0};
        std::uint64_t earlyStops{0};
        bool optimize{false};
        double rewireFactor{1.5};
        bool retimeSolutions{true};
        std::uint32_t seed{0};
        bool connectToNewRoots{true};

        // State of the search
        Tree startTree, goalTree;
        std::vector<Vertex *> allVertices;
        std::vector<ob::State *> goalConfigurations;  // see rememberGoalConfiguration()
        double startTime{0.0};
        double bestArrival{kInf};
        og::PathGeometricPtr bestPath;
        std::vector<Improvement> history;
        std::uint64_t iterations{0};
        unsigned int batch{0};
        unsigned int iterationsInBatch{0};
        double timeLowest{kInf};    // earliest possible arrival (over known goal configurations)
        double timeUpper{kInf};     // upper end of goal times of the current batch
        double durationScale{1.0};  // duration unit of the batch ranges (see updateBounds)
        /** One known goal configuration's scan for the earliest time at which it is valid (see
            arrivalBoundReaches). */
        struct GoalScan
        {
            ob::State *state;   // the configuration, at the time being tested
            double base;        // its earliest reachable arrival (velocity limits, goal window)
            unsigned int next;  // index of the next scan time base + next * step to test
            bool found;         // the scan time of index next is valid
            double invalid;     // found, next > 0: the latest time seen invalid before it
            double valid;       // found, next > 0: the earliest time seen valid after that
        };
        std::vector<GoalScan> goalScans;
        bool goalScansReady{false};
        unsigned int goalScanQueries{0};
        bool directTried{false};                               // see directAtBound()
        const og::PathGeometric *certifiedCandidate{nullptr};  // passed the fine grid already
        bool setupDone{false};
        bool seeded{false};
        std::chrono::steady_clock::time_point solveStart;

        ob::SpaceInformationPtr si() const { return planner->getSpaceInformation(); }

        void freeAll()
        {
            for (Vertex *v : allVertices)
            {
                if (v->state != nullptr)
                    planner->si_->freeState(v->state);
                delete v;
            }
            allVertices.clear();
            startTree = Tree{};
            goalTree = Tree{};
            goalTree.goalTree = true;
            freeGoalConfigurations();
            bestArrival = kInf;
            bestPath.reset();
            history.clear();
            iterations = 0;
            batch = 0;
            iterationsInBatch = 0;
            timeLowest = kInf;
            timeUpper = kInf;
            certificationRejections = 0;
            earlyStops = 0;
            freeGoalScans();
            seeded = false;
        }

        Vertex *newVertex(const ob::State *state, bool goal)
        {
            auto *v = new Vertex;
            v->state = planner->si_->cloneState(state);
            v->goalTree = goal;
            v->time = SpaceTimeStateSpace::getStateTime(state);
            allVertices.push_back(v);
            return v;
        }

        static void attach(Vertex *child, Vertex *parent)
        {
            child->parent = parent;
            parent->children.push_back(child);
            if (child->goalTree)
                child->root = parent->root;
        }

        // ---------------------------------------------------------------------------------------
        // Nearest neighbours (directed)

        /** Start tree: argmin_v d(v, target) over vertices v earlier than the target. */
        Vertex *nearestForward(const Tree &tree, const ob::State *target, double &bestDist) const
        {
            const double tq = SpaceTimeStateSpace::getStateTime(target);
            const double w = 1.0 - space->getLambda();
            bestDist = kInf;
            Vertex *best = nullptr;
            auto it = tree.byTime.upper_bound(tq);
            while (it != tree.byTime.begin())
            {
                --it;
                if (w * (tq - it->first) >= bestDist)
                    break;
                const double d = space->distance(it->second->state, target);
                if (d < bestDist)
                {
                    bestDist = d;
                    best = it->second;
                }
            }
            return best;
        }

        /** Goal tree: argmin_v d(target, v) over vertices v later than the target. */
        Vertex *nearestBackward(const Tree &tree, const ob::State *target, double &bestDist) const
        {
            const double tq = SpaceTimeStateSpace::getStateTime(target);
            const double w = 1.0 - space->getLambda();
            bestDist = kInf;
            Vertex *best = nullptr;
            auto it = tree.byTime.lower_bound(tq);
            for (; it != tree.byTime.end(); ++it)
            {
                if (w * (it->first - tq) >= bestDist)
                    break;
                if (optimize && it->second->root->time >= bestArrival)
                    continue;  // leads only to goals no better than the best solution
                const double d = space->distance(target, it->second->state);
                if (d < bestDist)
                {
                    bestDist = d;
                    best = it->second;
                }
            }
            return best;
        }

        // ---------------------------------------------------------------------------------------
        // Time bounds (Alg. 3, update_bounds)

        double minTravelToGoals(const ob::State *spatial) const
        {
            double best = kInf;
            for (const ob::State *g : goalConfigurations)
                best = std::min(best, space->minTravelTimeSpatial(spatial, g));
            return best;
        }

        double goalWindowLo() const
        {
            double lo = space->getMinTime();
            if (auto *tg = dynamic_cast<const TimedGoal *>(planner->pdef_->getGoal().get()))
                lo = std::max(lo, tg->getTimeLo());
            return lo;
        }

        double goalWindowHi() const
        {
            double hi = space->getMaxTime();
            if (auto *tg = dynamic_cast<const TimedGoal *>(planner->pdef_->getGoal().get()))
                hi = std::min(hi, tg->getTimeHi());
            return hi;
        }

        /** Time a robot needs to cross the whole space at full speed: the scale for time ranges
            before any goal configuration is known. */
        double crossingTime() const { return std::max(1e-6, space->getMaximumExtent() / space->getVMax()); }

        void updateBounds()
        {
            const double windowLo = std::max(goalWindowLo(), startTime);
            const double windowHi = goalWindowHi();
            if (std::isfinite(bestArrival) && optimize)
            {
                // Anytime: only strictly better arrivals are of interest.
                timeUpper = std::min(windowHi, bestArrival);
                return;
            }
            double lowest = windowLo;
            double travel = crossingTime();
            if (!goalConfigurations.empty())
            {
                travel = kInf;
                for (Vertex *root : startTree.roots)
                    travel = std::min(travel, minTravelToGoals(SpaceTimeStateSpace::getSpaceComponent(root->state)));
                lowest = std::max(windowLo, startTime + travel);
            }
            timeLowest = lowest;
            // Batch k samples goal times up to t_lo + (factor * growth^k - 1) * duration scale, the
            // duration scale being the earliest arrival's duration (time to cross the space if the
            // goal is where the robot starts).
            durationScale = std::max(lowest - startTime, std::max(travel, 1e-3 * crossingTime()));
            timeUpper = batchUpper(batch);
        }

        /** With a probe batch, batch k >= 1 is what batch k - 1 would be without it. */
        bool probing() const { return sampleEarlyTimes && timeBoundProbe > 1.0; }
        double growthExponent(unsigned int j) const { return static_cast<double>(probing() ? (j > 0 ? j - 1 : 0) : j); }

        /** Iterations of the current batch: batch_size * growth^k. The time range grows by the same
            factor, so the density of samples per unit of time stays constant instead of thinning
            out geometrically while nothing is found (which would bury e.g. a door that opens only
            for a while under samples at ever later times). */
        double batchLength() const
        {
            const double scheduled = static_cast<double>(batchSize) * std::pow(timeBoundGrowth, growthExponent(batch));
            // Batches also grow with the trees: a wider range only helps once the trees have had
            // as many iterations to connect in this one as they have vertices.
            return std::max(scheduled, batchTreeFactor * static_cast<double>(startTree.size() + goalTree.size()));
        }

        /** The upper end of the time range one sample (or goal root) is drawn from. Without
            sample_early_times: the current batch's bound H. With it: t_lo + D ((1 + (H - t_lo) / D)^u - 1)
            for u uniform in [0, 1], D the duration scale (the earliest arrival's duration): the
            duration up to the bound is log-uniform with offset D, so a sample's time falls in
            [t_lo, t_lo + D] with a probability that shrinks only with the logarithm of the horizon
            (at H = t_lo + 1000 D still 10 %), while the horizon itself keeps growing as long as
            nothing is found. */
        double drawUpper()
        {
            const double hi = batchUpper(batch);
            if (!sampleEarlyTimes || !std::isfinite(hi) || !std::isfinite(timeLowest) || !(hi > timeLowest) ||
                !(durationScale > 0.0))
                return hi;
            const double range = hi - timeLowest;
            return std::min(
                hi, timeLowest + durationScale * (std::pow(1.0 + range / durationScale, rng.uniform01()) - 1.0));
        }

        /** Upper end of the goal times of batch j (see updateBounds). */
        double batchUpper(unsigned int j) const
        {
            const double windowHi = goalWindowHi();
            // The probe batch first (off by default): a narrow range right above the earliest
            // arrival, where a path that only needs a small detour is found before the wider
            // first batch offers the easy connections at late times. Measured 2026-12-24 with
            // probe 1.2: per_joint_limits median first arrival 1.099 -> 1.001 x the optimum, but
            // door7d 1.090 -> 1.101, and one door2d path of 100 failed the dense check after
            // passing the 100x one (an earlier version: door2d seed 94 grazed the door's corner
            // between the fine checks), so not the default.
            const double factor =
                probing() && j == 0 ? timeBoundProbe : timeBoundFactor * std::pow(timeBoundGrowth, growthExponent(j));
            const double upper = std::min(windowHi, timeLowest + (factor - 1.0) * durationScale);
            return std::max(upper, std::min(windowHi, timeLowest));
        }

        /** The time range samples are drawn from: [lowest arrival, bound of the current batch], or
            up to the best arrival in anytime mode. */
        std::pair<double, double> sampleTimeRange()
        {
            const double lowest = std::isfinite(timeLowest) ? timeLowest : std::max(goalWindowLo(), startTime);
            if (optimize && std::isfinite(bestArrival))
                return {lowest, std::min(goalWindowHi(), bestArrival)};
            return {lowest, std::max(lowest, drawUpper())};
        }

        // ---------------------------------------------------------------------------------------
        // Sampling

        /** The best arrival equals the earliest possible one: nothing left to improve. */
        bool isProvablyOptimal() const
        {
            return bestArrival <= timeLowest + 1e-9 * std::max(1.0, std::abs(timeLowest));
        }

        /** Add a goal root at a time in [timeLowest, timeUpper] (Alg. 3 lines 4-7). */
        bool addGoalRoot(ob::State *scratch)
        {
            const ob::Goal *goal = planner->pdef_->getGoal().get();
            const auto *timed = dynamic_cast<const TimedGoal *>(goal);
            const auto *sampleable = dynamic_cast<const ob::GoalSampleableRegion *>(goal);
            if (sampleable == nullptr || !sampleable->canSample())
                return false;
            const auto [lo, hi] = sampleTimeRange();
            if (optimize && std::isfinite(bestArrival) && !(lo < bestArrival))
                return false;
            double t = (hi > lo) ? rng.uniformReal(lo, hi) : lo;
            if (optimize && std::isfinite(bestArrival) && t >= bestArrival)
                t = lo + (bestArrival - lo) * rng.uniform01();
            if (timed != nullptr)
            {
                if (!timed->sampleAtTime(t, scratch, rng))
                    return false;  // lazy sampler has nothing (yet)
            }
            else
            {
                // Generic goal: its sample carries a time of its own, which we overwrite (the
                // planner chooses the arrival time).
                sampleable->sampleGoal(scratch);
                SpaceTimeStateSpace::setStateTime(scratch, t);
            }
            // The root must be reachable from some start root at that time.
            bool reachable = false;
            for (Vertex *root : startTree.roots)
                reachable = reachable || space->isReachable(root->state, scratch);
            if (!reachable)
            {
                // Move it to the earliest reachable time if that is still inside this batch.
                double earliest = kInf;
                for (Vertex *root : startTree.roots)
                    earliest = std::min(earliest, root->time + space->minTravelTime(root->state, scratch));
                if (timed != nullptr || !(earliest <= hi))
                {
                    // A time-conditioned goal is only a goal at the time it was sampled for, but
                    // its configuration still informs the time bounds.
                    rememberGoalConfiguration(scratch);
                    return false;
                }
                SpaceTimeStateSpace::setStateTime(scratch, earliest);
            }
            if (!planner->si_->satisfiesBounds(scratch) || !planner->si_->isValid(scratch))
            {
                rememberGoalConfiguration(scratch);
                return false;
            }
            Vertex *v = newVertex(scratch, true);
            v->root = v;
            goalTree.roots.push_back(v);
            goalTree.add(v);
            rememberGoalConfiguration(scratch);
            return true;
        }

        /** Goal configurations seen so far (owned spatial states, distinct, at most
            kMaxGoalConfigurations): they give the earliest arrival for the time bounds and the
            conditional sampling, and stay goal configurations even when their roots are pruned. */
        static constexpr std::size_t kMaxGoalConfigurations = 256;

        void rememberGoalConfiguration(const ob::State *st)
        {
            const ob::StateSpace *q = space->getSpaceComponentSpace().get();
            const ob::State *spatial = SpaceTimeStateSpace::getSpaceComponent(st);
            for (const ob::State *g : goalConfigurations)
                if (q->distance(g, spatial) <= 1e-12)
                    return;
            if (goalConfigurations.size() >= kMaxGoalConfigurations)
                return;
            const bool firstKnown = goalConfigurations.empty();
            goalConfigurations.push_back(q->cloneState(spatial));
            if (firstKnown)
                updateBounds();
        }

        void freeGoalConfigurations()
        {
            if (space != nullptr)
                for (ob::State *g : goalConfigurations)
                    space->getSpaceComponentSpace()->freeState(g);
            goalConfigurations.clear();
        }

        /** Alg. 3 lines 8-9: a configuration, then a time from which it can be reached from the start
            and from which some known goal can be reached before the current time bound. */
        bool sampleSpaceTime(ob::State *out)
        {
            ob::State *q = SpaceTimeStateSpace::getSpaceComponent(out);
            for (int attempt = 0; attempt < 32; ++attempt)
            {
                spatialSampler->sampleUniform(q);
                double tMin = kInf;
                for (Vertex *root : startTree.roots)
                    tMin = std::min(tMin, root->time + space->minTravelTimeSpatial(
                                                           SpaceTimeStateSpace::getSpaceComponent(root->state), q));
                double tMax = sampleTimeRange().second;
                if (!goalConfigurations.empty())
                    tMax -= minTravelToGoals(q);
                tMax = std::min(tMax, space->getMaxTime());
                if (!(tMin <= tMax) || !std::isfinite(tMax))
                    continue;
                SpaceTimeStateSpace::setStateTime(out, tMax > tMin ? rng.uniformReal(tMin, tMax) : tMin);
                if (planner->si_->isValid(out))
                    return true;
            }
            return false;
        }

        // ---------------------------------------------------------------------------------------
        // Tree growth

        /** Extend \a tree towards \a target by at most range (forward in time for the start tree,
            backward for the goal tree). */
        Growth extend(Tree &tree, const ob::State *target, ob::State *scratch, Vertex *&added)
        {
            added = nullptr;
            double d = kInf;
            Vertex *near = tree.goalTree ? nearestBackward(tree, target, d) : nearestForward(tree, target, d);
            if (near == nullptr || !std::isfinite(d))
                return Growth::Trapped;
            const bool reach = d <= range;
            const ob::State *next = target;
            if (!reach)
            {
                space->interpolate(near->state, target, range / d, scratch);
                next = scratch;
            }
            const bool valid = tree.goalTree ? planner->si_->checkMotion(next, near->state)
                                             : planner->si_->checkMotion(near->state, next);
            if (!valid)
                return Growth::Trapped;
            Vertex *v = newVertex(next, tree.goalTree);
            // Goal-tree rewiring lowers arrival times, which only matters once a solution exists.
            const bool rewire = tree.goalTree && optimize && std::isfinite(bestArrival);
            if (rewire)
                chooseGoalParent(v, near);
            else
                attach(v, near);
            tree.add(v);
            if (rewire)
                rewireGoalTree(v);
            added = v;
            return reach ? Growth::Reached : Growth::Advanced;
        }

        Growth connect(Tree &tree, const ob::State *target, ob::State *scratch, Vertex *&last,
                       const ob::PlannerTerminationCondition &ptc)
        {
            Growth g = Growth::Advanced;
            last = nullptr;
            // A connection can span a long time (many range-sized steps): honour the termination
            // condition inside it too.
            while (g == Growth::Advanced && !ptc)
            {
                Vertex *added = nullptr;
                g = extend(tree, target, scratch, added);
                if (added != nullptr)
                    last = added;
            }
            return g;
        }

        // ---------------------------------------------------------------------------------------
        // Anytime mode: goal-tree rewiring and pruning

        /** RRT*-style shrinking radius: rewire_factor * range * (log n / n)^(1 / (d + 1)), with n the
            goal tree's size and d + 1 the space-time dimension, so rewiring stays local as the tree
            grows. */
        double rewireRadius() const
        {
            const double n = static_cast<double>(std::max<std::size_t>(goalTree.size(), 2));
            const double dim = static_cast<double>(space->getDimension());
            return rewireFactor * range * std::min(1.0, std::pow(std::log(n) / n, 1.0 / dim) * 2.0);
        }

        /** Vertices of the goal tree whose symmetric distance to v is at most r. */
        void goalNeighbours(const Vertex *v, double r, std::vector<Vertex *> &out) const
        {
            out.clear();
            const double w = 1.0 - space->getLambda();
            const double dtMax = w > 0.0 ? r / w : kInf;
            auto it = goalTree.byTime.lower_bound(v->time - dtMax);
            for (; it != goalTree.byTime.end() && it->first <= v->time + dtMax; ++it)
                if (it->second != v && space->symmetricDistance(it->second->state, v->state) <= r)
                    out.push_back(it->second);
        }

        /** Parent of a new goal-tree vertex: among later neighbours it can reach, the one whose root
            (arrival) is earliest. Cost in the goal tree is the arrival time of the root. */
        void chooseGoalParent(Vertex *v, Vertex *defaultParent)
        {
            Vertex *best = defaultParent;
            std::vector<Vertex *> nbrs;
            goalNeighbours(v, rewireRadius(), nbrs);
            // Only later vertices with an earlier root can improve on the default parent.
            nbrs.erase(
                std::remove_if(nbrs.begin(), nbrs.end(),
                               [&](Vertex *u) { return u->time <= v->time || u->root->time >= best->root->time; }),
                nbrs.end());
            std::sort(nbrs.begin(), nbrs.end(), [](Vertex *a, Vertex *b) { return a->root->time < b->root->time; });
            for (Vertex *u : nbrs)
            {
                if (u->root->time >= best->root->time)
                    break;
                if (u->time > v->time && space->isReachable(v->state, u->state) &&
                    planner->si_->checkMotion(v->state, u->state))
                {
                    best = u;
                    break;
                }
            }
            attach(v, best);
        }

        /** Give a whole subtree a new root (iteratively: trees can be thousands of vertices deep). */
        static void setRootRecursively(Vertex *v, Vertex *root)
        {
            std::vector<Vertex *> stack{v};
            while (!stack.empty())
            {
                Vertex *u = stack.back();
                stack.pop_back();
                u->root = root;
                stack.insert(stack.end(), u->children.begin(), u->children.end());
            }
        }

        static void detachFromParent(Vertex *v)
        {
            if (v->parent == nullptr)
                return;
            auto &siblings = v->parent->children;
            siblings.erase(std::remove(siblings.begin(), siblings.end(), v), siblings.end());
            v->parent = nullptr;
        }

        void rewireGoalTree(Vertex *v)
        {
            std::vector<Vertex *> nbrs;
            goalNeighbours(v, rewireRadius(), nbrs);
            for (Vertex *u : nbrs)
            {
                if (u->time >= v->time || u->root->time <= v->root->time || u->parent == nullptr)
                    continue;
                if (!space->isReachable(u->state, v->state) || !planner->si_->checkMotion(u->state, v->state))
                    continue;
                // v cannot be a descendant of u: descendants of u are earlier than u, v is later.
                detachFromParent(u);
                u->parent = v;
                v->children.push_back(u);
                setRootRecursively(u, v->root);
            }
        }

        /** Remove vertices that cannot lead to an arrival earlier than the best one. */
        void prune()
        {
            auto keepStart = [&](const Vertex *v) {
                if (v->parent == nullptr)
                    return true;  // start roots stay
                return v->time + minTravelToGoals(SpaceTimeStateSpace::getSpaceComponent(v->state)) < bestArrival;
            };
            auto keepGoal = [&](const Vertex *v) { return v->root->time < bestArrival; };
            std::vector<Vertex *> survivors;
            survivors.reserve(allVertices.size());
            std::vector<Vertex *> doomed;
            // A start-tree vertex that goes also takes its subtree (see the note on the triangle
            // inequality of travel times in the class documentation); mark subtrees first.
            std::vector<char> removeMark(allVertices.size(), 0);
            std::unordered_map<Vertex *, std::size_t> index;
            index.reserve(allVertices.size());
            for (std::size_t i = 0; i < allVertices.size(); ++i)
                index[allVertices[i]] = i;
            std::vector<Vertex *> stack;
            auto markSubtree = [&](Vertex *v) {
                stack.assign(1, v);
                while (!stack.empty())
                {
                    Vertex *u = stack.back();
                    stack.pop_back();
                    removeMark[index[u]] = 1;
                    stack.insert(stack.end(), u->children.begin(), u->children.end());
                }
            };
            for (Vertex *v : allVertices)
                if (!removeMark[index[v]] && !(v->goalTree ? keepGoal(v) : keepStart(v)))
                    markSubtree(v);
            for (std::size_t i = 0; i < allVertices.size(); ++i)
            {
                Vertex *v = allVertices[i];
                if (removeMark[i])
                    doomed.push_back(v);
                else
                    survivors.push_back(v);
            }
            if (doomed.empty())
                return;
            for (Vertex *v : doomed)
                if (v->parent != nullptr && !removeMark[index[v->parent]])
                    detachFromParent(v);
            rebuildIndexes(survivors);
            for (Vertex *v : doomed)
            {
                planner->si_->freeState(v->state);
                delete v;
            }
        }

        void rebuildIndexes(std::vector<Vertex *> &survivors)
        {
            allVertices.swap(survivors);
            startTree.byTime.clear();
            startTree.roots.clear();
            goalTree.byTime.clear();
            goalTree.roots.clear();
            for (Vertex *v : allVertices)
            {
                Tree &t = v->goalTree ? goalTree : startTree;
                t.byTime.emplace(v->time, v);
                if (v->parent == nullptr)
                    t.roots.push_back(v);
            }
        }

        // ---------------------------------------------------------------------------------------
        // Solutions

        og::PathGeometricPtr extractPath(Vertex *startSide, Vertex *goalSide) const
        {
            auto path = std::make_shared<og::PathGeometric>(planner->si_);
            std::vector<const Vertex *> forward;
            for (const Vertex *v = startSide; v != nullptr; v = v->parent)
                forward.push_back(v);
            std::reverse(forward.begin(), forward.end());
            for (const Vertex *v : forward)
                path->append(v->state);
            // goalSide is the goal-tree copy of startSide's state: skip it, follow parents to the root.
            for (const Vertex *v = goalSide->parent; v != nullptr; v = v->parent)
                path->append(v->state);
            return path;
        }

        bool isGoalAtTime(const ob::State *st) const
        {
            const ob::Goal *goal = planner->pdef_->getGoal().get();
            if (auto *timed = dynamic_cast<const TimedGoal *>(goal))
                return timed->isSatisfied(st);
            const double t = SpaceTimeStateSpace::getStateTime(st);
            return t >= space->getMinTime() && t <= space->getMaxTime();
        }

        /** Removes \a top and everything below it in its tree (start tree: later vertices reached
            through it; goal tree: earlier vertices that lead through it). */
        void removeSubtree(Vertex *top)
        {
            std::unordered_map<Vertex *, char> doomed;
            std::vector<Vertex *> stack{top};
            while (!stack.empty())
            {
                Vertex *u = stack.back();
                stack.pop_back();
                doomed[u] = 1;
                stack.insert(stack.end(), u->children.begin(), u->children.end());
            }
            detachFromParent(top);
            std::vector<Vertex *> survivors;
            survivors.reserve(allVertices.size());
            for (Vertex *v : allVertices)
                if (doomed.count(v) == 0)
                    survivors.push_back(v);
            rebuildIndexes(survivors);
            for (const auto &entry : doomed)
            {
                planner->si_->freeState(entry.first->state);
                delete entry.first;
            }
        }

        /** Checks every motion of the connection's path (tree edges all of them) with \a factor
            times the validator's resolution and the temporal clearance (factor 1: only the shifted
            checks; the tree's motions already passed the validator); the first that fails is cut
            from its tree with what hangs below it, so the search cannot connect through it again. */
        bool certifyConnection(Vertex *startSide, Vertex *goalSide, unsigned int factor)
        {
            const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(planner->si_->getMotionValidator().get());
            if (mv == nullptr)
                return true;
            const double clearance = timeClearanceSteps * mv->getTimeResolution();
            const auto passes = [&](const ob::State *a, const ob::State *b) {
                return factor > 1u ? mv->checkMotionRefined(a, b, factor, clearance)
                                   : mv->checkMotionShifted(a, b, clearance);
            };
            std::vector<Vertex *> forward;
            for (Vertex *v = startSide; v != nullptr; v = v->parent)
                forward.push_back(v);
            std::reverse(forward.begin(), forward.end());
            for (std::size_t i = 1; i < forward.size(); ++i)
                if (!passes(forward[i - 1]->state, forward[i]->state))
                {
                    removeSubtree(forward[i]);
                    return false;
                }
            // goalSide holds startSide's state; goal-tree edges run from a vertex to its parent.
            for (Vertex *v = goalSide; v->parent != nullptr; v = v->parent)
                if (!passes(v->state, v->parent->state))
                {
                    removeSubtree(v);
                    return false;
                }
            return true;
        }

        /** Whether the validator has a clearance bound (SpaceTimeMotionValidator::setClearance),
            which makes fine-grid checks cost a few clearance queries per motion. */
        bool fineChecksCheap() const
        {
            const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(planner->si_->getMotionValidator().get());
            return mv != nullptr && mv->hasClearance();
        }

        /** The temporal clearance of certified motions: time_clearance time steps of the validator. */
        double clearanceSeconds() const
        {
            const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(planner->si_->getMotionValidator().get());
            return mv != nullptr ? timeClearanceSteps * mv->getTimeResolution() : 0.0;
        }

        // ---------------------------------------------------------------------------------------
        // A lower bound on the arrival, to stop improving a solution that is already close to it

        void freeGoalScans()
        {
            for (GoalScan &g : goalScans)
                planner->si_->freeState(g.state);
            goalScans.clear();
            goalScansReady = false;
            goalScanQueries = 0;
            directTried = false;
        }

        /** The goal's configurations when the goal has a fixed, finite set of them (GoalState,
            GoalStates, a TimedGoal without a sampler), each at its earliest reachable arrival;
            nothing otherwise (a region or a sampler, GoalLazySamples too: other configurations may
            be valid earlier). */
        void prepareGoalScans()
        {
            goalScansReady = true;
            const ob::Goal *goal = planner->pdef_->getGoal().get();
            std::vector<ob::State *> configurations;
            const auto add = [&](const ob::State *spaceTime) {
                configurations.push_back(planner->si_->cloneState(spaceTime));
            };
            if (const auto *single = dynamic_cast<const ob::GoalState *>(goal))
                add(single->getState());
            else if (const auto *several = dynamic_cast<const ob::GoalStates *>(goal);
                     several != nullptr && dynamic_cast<const ob::GoalLazySamples *>(goal) == nullptr)
                for (std::size_t i = 0; i < several->getStateCount(); ++i)
                    add(several->getState(static_cast<unsigned int>(i)));
            else if (const auto *timed = dynamic_cast<const TimedGoal *>(goal);
                     timed != nullptr && !timed->hasSampler())
                for (const Configuration &q : timed->knownConfigurations())
                {
                    ob::State *st = planner->si_->allocState();
                    space->getSpaceComponentSpace()->copyFromReals(SpaceTimeStateSpace::getSpaceComponent(st), q);
                    configurations.push_back(st);
                }
            const double windowLo = std::max(goalWindowLo(), startTime);
            for (ob::State *st : configurations)
            {
                double base = kInf;
                for (Vertex *root : startTree.roots)
                    base = std::min(base, root->time + space->minTravelTimeSpatial(
                                                           SpaceTimeStateSpace::getSpaceComponent(root->state),
                                                           SpaceTimeStateSpace::getSpaceComponent(st)));
                goalScans.push_back({st, std::max(windowLo, base), 0u, false, kInf, kInf});
            }
        }

        /** Whether no certified path can arrive before \a target, as far as a scan of the goal
            configurations' validity in time shows: configuration g cannot be reached before its
            base b_g (velocity limits, goal window), and a certified path's last state (g, A) passes
            the validity check also clearance seconds earlier (the temporal clearance), so with the
            scan times b_g + j h (h: the validator's time step) up to index J invalid, A >= b_g +
            (J - 1) h + clearance; once a scan time is valid, kGoalScanBisections bisection steps
            between it and the one before narrow the change to h / 64, and A >= the latest time
            seen invalid + clearance. This is a heuristic bound (a valid moment between two scan times
            escapes the scan): it only decides when to stop improving a path, never whether a path
            is valid. Without a finite set of goal configurations the bound is the earliest
            reachable arrival. The scans resume where they stopped and cost at most kMaxGoalScan
            validity queries per solve(). */
        static constexpr unsigned int kMaxGoalScan = 512;
        static constexpr unsigned int kGoalScanBisections = 6;

        /** Whether goal configuration \a g is a valid goal state at time \a t. */
        bool goalValidAt(GoalScan &g, double t)
        {
            SpaceTimeStateSpace::setStateTime(g.state, t);
            ++goalScanQueries;
            return planner->si_->satisfiesBounds(g.state) && planner->si_->isValid(g.state) && isGoalAtTime(g.state);
        }

        bool arrivalBoundReaches(double target)
        {
            if (!goalScansReady)
                prepareGoalScans();
            if (goalScans.empty())
                return timeLowest >= target;
            const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(planner->si_->getMotionValidator().get());
            const double step = mv != nullptr ? mv->getTimeResolution() : 0.0;
            const double clearance = clearanceSeconds();
            const auto bound = [&](const GoalScan &g) {
                if (g.next == 0)
                    return g.base;
                return g.found ? g.invalid + clearance : g.base + (g.next - 1) * step + clearance;
            };
            for (GoalScan &g : goalScans)
            {
                while (!g.found && bound(g) < target && step > 0.0 && goalScanQueries < kMaxGoalScan)
                {
                    const double t = g.base + g.next * step;
                    if (!(t <= goalWindowHi()))
                    {
                        g.base = kInf;  // never a goal
                        break;
                    }
                    if (!goalValidAt(g, t))
                    {
                        ++g.next;
                        continue;
                    }
                    g.found = true;
                    if (g.next > 0)
                    {
                        g.invalid = t - step;
                        g.valid = t;
                        for (unsigned int k = 0; k < kGoalScanBisections; ++k)
                        {
                            const double mid = 0.5 * (g.invalid + g.valid);
                            (goalValidAt(g, mid) ? g.valid : g.invalid) = mid;
                        }
                    }
                }
                if (bound(g) < target)
                    return false;
            }
            return true;
        }

        /** The earliest arrival at which the goal scan found goal configuration \a g valid, with
            the temporal clearance (+inf while the scan has not found one). */
        double scannedArrival(const GoalScan &g) const
        {
            if (!g.found)
                return kInf;
            return g.next == 0 ? g.base : g.valid + clearanceSeconds();
        }

        /** The direct candidate: wait at a start configuration, then the straight motion at full
            speed to the goal configuration the scan found valid earliest, arriving just then (with
            the temporal clearance) - if that passes the fine grid, no path of the heuristic bound's
            kind arrives more than one scan step earlier. It is the earliest candidate there can
            be, so it is certified right here (earliestCertified would check it first); nothing
            when the scan found no time before \a before or the motion fails. Tried once per
            solve(): the same motion fails again. */
        og::PathGeometricPtr directAtBound(double before, const SpaceTimePathSimplifier &simplifier)
        {
            if (directTried)
                return nullptr;
            directTried = true;
            const GoalScan *goal = nullptr;
            for (const GoalScan &g : goalScans)
                if (goal == nullptr || scannedArrival(g) < scannedArrival(*goal))
                    goal = &g;
            if (goal == nullptr || !(scannedArrival(*goal) < std::min(before, bestArrival)))
                return nullptr;
            const ob::State *q = SpaceTimeStateSpace::getSpaceComponent(goal->state);
            Vertex *from = nullptr;
            double travel = kInf;
            for (Vertex *root : startTree.roots)
            {
                const double t = space->minTravelTimeSpatial(SpaceTimeStateSpace::getSpaceComponent(root->state), q);
                if (from == nullptr || root->time + t < from->time + travel)
                {
                    from = root;
                    travel = t;
                }
            }
            if (from == nullptr)
                return nullptr;
            const double arrival = std::max(scannedArrival(*goal), from->time + travel);
            auto path = std::make_shared<og::PathGeometric>(planner->si_);
            path->append(from->state);
            ob::State *st = planner->si_->cloneState(from->state);
            const double depart = arrival - travel;
            if (depart > from->time)
            {
                SpaceTimeStateSpace::setStateTime(st, depart);
                path->append(st);
            }
            planner->si_->copyState(st, goal->state);
            SpaceTimeStateSpace::setStateTime(st, arrival);
            path->append(st);
            planner->si_->freeState(st);
            if (!isGoalAtTime(path->getState(path->getStateCount() - 1)) ||
                !simplifier.isValidRefined(*path, certificationFactor, clearanceSeconds()))
                return nullptr;
            return path;
        }

        /** Whether a solution arriving at \a arrival is within stop_slack of the arrival bound:
            then further candidates could gain at most that fraction of its duration. */
        bool closeToBound(double arrival)
        {
            if (!std::isfinite(arrival))
                return false;
            const double duration = arrival - startTime;
            return arrivalBoundReaches(startTime + duration / (1.0 + stopSlack));
        }

        /** Returns whether the connection became a reported solution. */
        bool reportSolution(Vertex *startSide, Vertex *goalSide)
        {
            // No path leaves the planner that a finer check would reject: the tree's motions were
            // checked at the motion validator's resolution only, so every motion is re-checked
            // certificationFactor times finer and with its temporal clearance. A connection that
            // fails is dropped (and its bad motion cut from the tree; the search goes on);
            // retiming and shortcuts certify what they change. The best arrival (and with it the
            // anytime bound and pruning) only ever comes from certified paths, so the anytime
            // phase cannot claim an arrival that no valid path has.
            const bool certify = certificationFactor > 1u || timeClearanceSteps > 0.0;
            // The temporal clearance first (two passes at the validator's resolution): it is what
            // fails near an event in time, and it cuts the failing tree motion. The fine grid is
            // checked once, on the path that is going to be reported (below), not on every
            // intermediate path: it costs certificationFactor passes.
            if (certify && !certifyConnection(startSide, goalSide, 1u))
            {
                ++certificationRejections;
                return false;
            }
            og::PathGeometricPtr raw = extractPath(startSide, goalSide);
            certifiedCandidate = nullptr;
            SpaceTimePathSimplifier simplifier(planner->si_, seed != 0 ? seed + 7919u : 0u);
            const std::vector<og::PathGeometricPtr> candidates = solutionCandidates(raw, certify, simplifier);
            bool rawRejected = false;
            const og::PathGeometricPtr path = earliestCertified(candidates, certify, simplifier, rawRejected);
            if (rawRejected)
            {
                // Cut the tree path's failing motion; the search goes on.
                certifyConnection(startSide, goalSide, certificationFactor);
                ++certificationRejections;
                return false;
            }
            if (!path)
                return false;
            const double arrival = SpaceTimePathSimplifier::arrivalTime(*path);
            if (!(arrival < bestArrival))
                return false;
            publishSolution(path, arrival);
            return true;
        }

        /** Candidates for reporting a connection's tree path \a raw (first), each with every motion through the
            validator and its temporal clearance;
            the earliest arrival that also passes the fine grid is reported (earliestCertified). */
        std::vector<og::PathGeometricPtr> solutionCandidates(const og::PathGeometricPtr &raw, bool certify,
                                                             SpaceTimePathSimplifier &simplifier)
        {
            std::vector<og::PathGeometricPtr> candidates{raw};
            // A tree path that already arrives at the earliest possible time cannot be improved.
            const double rawArrival = SpaceTimePathSimplifier::arrivalTime(*raw);
            const bool rawOptimal = rawArrival <= timeLowest + 1e-9 * std::max(1.0, std::abs(timeLowest));
            // Certified: every further candidate (a retiming stage, a shortcut) is skipped once
            // the earliest one so far is within stop_slack of the arrival bound
            // (arrivalBoundReaches): it could gain at most that fraction of the duration, at the
            // cost of most of the post-processing. The fine grid still certifies what is reported.
            double earliest = rawArrival;
            bool stopped = false;
            const auto closeEnough = [&](const og::PathGeometric &p) {
                earliest = std::min(earliest, SpaceTimePathSimplifier::arrivalTime(p));
                if (stopped || !certify || !closeToBound(earliest))
                    return stopped;
                stopped = true;
                ++earlyStops;
                return true;
            };
            if (retimeSolutions && !(certify && (rawOptimal || closeEnough(*raw))))
            {
                if (certify)
                    if (og::PathGeometricPtr direct = directAtBound(rawArrival, simplifier))
                    {
                        candidates.push_back(direct);
                        certifiedCandidate = direct.get();
                        if (closeEnough(*direct))
                            return candidates;
                    }
                SpaceTimePathSimplifier::RetimeOptions options;
                options.marginSteps = timeClearanceSteps;
                // Certified: moved motions pass the temporal clearance while retiming, the fine
                // grid once on the path to be reported (below).
                options.certifyFactor = certify ? 1u : certificationFactor;
                // Pieces of 0.5 % of the extent (a robot may wait right before a door that opens
                // late), waits and bisection. They find the boundaries of what the check sees; only
                // the certification's clearance keeps paths at a distance from them (without it,
                // measured on door2d and door7d: most retimed paths failed a 100x finer check).
                const bool refine = refinedRetiming && certify;
                options.maxPieceLength = refine ? 0.005 * space->getSpaceComponentSpace()->getMaximumExtent() : 0.0;
                options.bisectionSteps = refine ? 6u : 0u;
                options.waits = refine;
                const auto isGoal = [this](const ob::State *s) { return isGoalAtTime(s); };
                SpaceTimePathSimplifier::RetimeOptions own = options;
                own.maxPieceLength = 0.0;
                own.candidatesPerState = 4;
                own.bisectionSteps = 0;
                SpaceTimePathSimplifier::RetimeOptions slow = options;
                slow.piecesOnlyWhereSlow = true;
                const auto retime = [&](og::PathGeometric &p, bool secondStage) {
                    if (!refine)
                    {
                        simplifier.retimeToEarliestArrival(p, 1, isGoal, options);
                        return;
                    }
                    // Two stages: the path's own states first (4 candidate times each, no
                    // bisection: few states, cheap), then pieces only where the result still
                    // crawls. A path that is at full speed after the first stage (no obstacle in
                    // the way of its timing) is not cut at all. Measured 2026-12-24 against pieces
                    // everywhere: 1d 0.46 -> 0.12 ms, 2d_door 0.72 -> 0.42 ms, door7d median first
                    // arrival 1.120 -> 1.113, the others within +-0.005.
                    simplifier.retimeToEarliestArrival(p, 1, isGoal, own);
                    if (secondStage && !closeEnough(p))
                        simplifier.retimeToEarliestArrival(p, 1, isGoal, slow);
                };
                auto retimed = std::make_shared<og::PathGeometric>(*raw);
                retime(*retimed, true);
                candidates.push_back(retimed);
                if (closeEnough(*retimed))
                    return candidates;
                // A tree path's detours cost arrival time once it is retimed (on a 7-D door open
                // for 8 <= t <= 14 the part after the door decides the arrival): also try shortcut
                // paths, retimed. Certified: the tree's own path is shortcut before it is retimed
                // (its slack in time lets a shortcut cross an obstacle that is there only for a
                // while, a door, at another place than the tree did), shortcut_candidates times
                // with as many attempts as the path has states, each retimed on its own; the
                // earliest arrival is kept; the pieces stage only for the two earliest of them after
                // the first stage. Measured 2026-12-24 (100 seeds) against one shortcut
                // of the retimed path with 10 attempts per state (as before): door7d median first
                // arrival 1.120 -> 1.090, moving_discs 1.106 -> 1.092, per_joint_limits
                // 1.108 -> 1.099, door2d 1.011 -> 1.006, 7d_ball unchanged at 1.029. Shortcuts are
                // checked at the validator's resolution while they are made and the result once
                // with the temporal clearance; one that fails is not used. Shortcuts can also make
                // the arrival later (a shortcut may run into a moving obstacle's time), hence the
                // comparison by arrival below. Both stages on every shortcut candidate instead of
                // the two earliest: door7d 1.091 -> 1.090, 7d_ball 2.5 -> 8 ms, late_goal_region
                // 2.5 -> 7.4 ms. Without the certification (tamp's settings): one shortcut of the
                // retimed path, as before.
                const bool retimedOptimal = SpaceTimePathSimplifier::arrivalTime(*retimed) <=
                                            timeLowest + 1e-9 * std::max(1.0, std::abs(timeLowest));
                const unsigned int shortcuts = !shortcutSolutions || (certify && retimedOptimal) ? 0u
                                               : certify                                         ? shortcutCandidates
                                                                                                 : 1u;
                // All of them: stopping at the first that does not gain was measured
                // (2026-12-24) to give back door7d 1.090 -> 1.102 and per_joint_limits
                // 1.099 -> 1.118 for 7d_ball 12 -> 5 ms.
                for (unsigned int k = 0; k < shortcuts; ++k)
                {
                    auto shortcut = std::make_shared<og::PathGeometric>(certify ? *raw : *retimed);
                    const unsigned int attempts = certify ? static_cast<unsigned int>(raw->getStateCount()) : 0u;
                    if (simplifier.shortcut(*shortcut, 1, attempts) > 0 &&
                        (!certify || simplifier.isValidRefined(*shortcut, 1u, clearanceSeconds())))
                    {
                        retime(*shortcut, !certify);
                        candidates.push_back(shortcut);
                        if (closeEnough(*shortcut))
                            return candidates;
                    }
                }
                if (refine && candidates.size() > 2)
                {
                    std::vector<std::size_t> first(candidates.size() - 2);
                    for (std::size_t k = 0; k < first.size(); ++k)
                        first[k] = k + 2;
                    std::stable_sort(first.begin(), first.end(), [&](std::size_t a, std::size_t b) {
                        return SpaceTimePathSimplifier::arrivalTime(*candidates[a]) <
                               SpaceTimePathSimplifier::arrivalTime(*candidates[b]);
                    });
                    for (std::size_t j = 0; j < std::min<std::size_t>(2, first.size()); ++j)
                    {
                        simplifier.retimeToEarliestArrival(*candidates[first[j]], 1, isGoal, slow);
                        if (closeEnough(*candidates[first[j]]))
                            break;
                    }
                }
            }
            return candidates;
        }

        /** The earliest-arriving candidate, earlier than the best so far, that passes the fine grid
            (when certifying); nothing when none does, with \a rawRejected set when the tree's own
            path (candidates[0]) was reached and failed. */
        og::PathGeometricPtr earliestCertified(const std::vector<og::PathGeometricPtr> &candidates, bool certify,
                                               const SpaceTimePathSimplifier &simplifier, bool &rawRejected) const
        {
            // Earliest arrival first; on a tie the retimed path, then the shortcut one, then the
            // tree's own (as before the candidates were compared: a shortcut only when earlier).
            std::vector<std::size_t> order;
            for (std::size_t i = 1; i < candidates.size(); ++i)
                order.push_back(i);
            order.push_back(0);
            std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
                return SpaceTimePathSimplifier::arrivalTime(*candidates[a]) <
                       SpaceTimePathSimplifier::arrivalTime(*candidates[b]);
            });
            for (std::size_t i : order)
            {
                if (!(SpaceTimePathSimplifier::arrivalTime(*candidates[i]) < bestArrival))
                    break;
                // No path leaves the planner that a finer check would reject.
                if (!certify || candidates[i].get() == certifiedCandidate ||
                    simplifier.isValidRefined(*candidates[i], certificationFactor, clearanceSeconds()))
                {
                    return candidates[i];
                }
                if (i == 0)
                {
                    // The tree's own path fails the fine grid.
                    rawRejected = true;
                    return nullptr;
                }
            }
            return nullptr;
        }

        /** Records a certified path as the best solution and hands it to the problem definition. */
        void publishSolution(const og::PathGeometricPtr &path, double arrival)
        {
            bestArrival = arrival;
            bestPath = path;
            const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - solveStart).count();
            history.push_back({elapsed, arrival});
            ob::PlannerSolution solution(path);
            solution.setPlannerName(planner->getName());
            // Rank solutions by the user's objective if there is one, by arrival time otherwise.
            ob::OptimizationObjectivePtr objective = planner->pdef_->getOptimizationObjective();
            if (objective)
            {
                const ob::Cost cost = path->cost(objective);
                solution.setOptimized(objective, cost, objective->isSatisfied(cost));
            }
            else
                solution.setOptimized(std::make_shared<ArrivalTimeObjective>(planner->si_), ob::Cost(arrival), true);
            planner->pdef_->addSolutionPath(solution);
            OMPL_DEBUG("%s: solution with arrival time %.4f after %.4f s (%llu iterations)", planner->getName().c_str(),
                       arrival, elapsed, static_cast<unsigned long long>(iterations));
            if (optimize)
            {
                updateBounds();
                prune();
            }
        }
    };

    // -------------------------------------------------------------------------------------------

    STRRT::STRRT(const ob::SpaceInformationPtr &si) : ob::Planner(si, "STRRT"), impl_(std::make_unique<Impl>(this))
    {
        specs_.approximateSolutions = false;
        specs_.optimizingPaths = true;
        specs_.directed = true;
        specs_.canReportIntermediateSolutions = true;

        declareParam<double>("range", this, &STRRT::setRange, &STRRT::getRange, "0.:1.:10000.");
        declareParam<double>("goal_bias", this, &STRRT::setGoalBias, &STRRT::getGoalBias, "0.:.05:1.");
        declareParam<double>("lambda", this, &STRRT::setLambda, &STRRT::getLambda, "0.05:.05:1.");
        declareParam<double>("time_bound_factor", this, &STRRT::setInitialTimeBoundFactor,
                             &STRRT::getInitialTimeBoundFactor, "1.0:.05:10.");
        declareParam<double>("time_bound_growth", this, &STRRT::setTimeBoundGrowth, &STRRT::getTimeBoundGrowth,
                             "1.01:.05:10.");
        declareParam<unsigned int>("batch_size", this, &STRRT::setBatchSize, &STRRT::getBatchSize, "1:1:100000");
        declareParam<bool>("optimize", this, &STRRT::setOptimize, &STRRT::getOptimize, "0,1");
        declareParam<double>("rewire_factor", this, &STRRT::setRewireFactor, &STRRT::getRewireFactor, "0.:.1:10.");
        declareParam<bool>("retime_solutions", this, &STRRT::setRetimeSolutions, &STRRT::getRetimeSolutions, "0,1");
        declareParam<unsigned int>("seed", this, &STRRT::setSeed, &STRRT::getSeed, "0:1:4294967295");
        declareParam<double>("batch_tree_factor", this, &STRRT::setBatchTreeFactor, &STRRT::getBatchTreeFactor,
                             "0.:.5:100.");
        declareParam<bool>("sample_early_times", this, &STRRT::setSampleEarlyTimes, &STRRT::getSampleEarlyTimes, "0,1");
        declareParam<unsigned int>("certification_factor", this, &STRRT::setCertificationFactor,
                                   &STRRT::getCertificationFactor, "1:1:1000");
        declareParam<bool>("refined_retiming", this, &STRRT::setRefinedRetiming, &STRRT::getRefinedRetiming, "0,1");
        declareParam<bool>("shortcut_solutions", this, &STRRT::setShortcutSolutions, &STRRT::getShortcutSolutions,
                           "0,1");
        declareParam<double>("time_bound_probe", this, &STRRT::setTimeBoundProbe, &STRRT::getTimeBoundProbe,
                             "1.:.05:10.");
        declareParam<double>("stop_slack", this, &STRRT::setStopSlack, &STRRT::getStopSlack, "0.:.005:1.");
        declareParam<unsigned int>("shortcut_candidates", this, &STRRT::setShortcutCandidates,
                                   &STRRT::getShortcutCandidates, "1:1:64");
        declareParam<double>("time_clearance", this, &STRRT::setTimeClearance, &STRRT::getTimeClearance, "0.:.5:10.");

        addPlannerProgressProperty("best cost REAL", [this] {
            std::ostringstream s;
            s.precision(17);
            s << impl_->bestArrival;
            return s.str();
        });
        addPlannerProgressProperty("iterations INTEGER", [this] { return std::to_string(impl_->iterations); });
    }

    STRRT::~STRRT()
    {
        impl_->freeAll();
    }

    void STRRT::setup()
    {
        ob::Planner::setup();
        impl_->space = dynamic_cast<const SpaceTimeStateSpace *>(si_->getStateSpace().get());
        if (impl_->space == nullptr)
            throw ompl::Exception(getName() + " needs an ompl_st::SpaceTimeStateSpace, got " +
                                  si_->getStateSpace()->getName());
        if (dynamic_cast<const SpaceTimeMotionValidator *>(si_->getMotionValidator().get()) == nullptr)
        {
            OMPL_INFORM("%s: installing ompl_st::SpaceTimeMotionValidator (time-aware motion checks)",
                        getName().c_str());
            si_->setMotionValidator(std::make_shared<SpaceTimeMotionValidator>(si_));
        }
        if (impl_->range <= 0.0)
        {
            // 6 % of the spatial extent, traversed at full speed, in Eq. 5 units. (It was 20 %: on
            // door7d, a 7-D wall with a hole open for 8 <= t <= 14, 16 seeds of 50 went unsolved
            // in 1 s at 20 %, none at 6 %; all other demo problems stay solved.)
            const double extent = impl_->space->getMaximumExtent();
            const double lambda = impl_->space->getLambda();
            impl_->range = 0.06 * extent * (lambda + (1.0 - lambda) / impl_->space->getVMax());
        }
        impl_->spatialSampler = impl_->space->getSpaceComponentSpace()->allocStateSampler();
        impl_->goalTree.goalTree = true;
        impl_->setupDone = true;
    }

    void STRRT::clear()
    {
        ob::Planner::clear();
        impl_->freeAll();
    }

    ob::PlannerStatus STRRT::solve(const ob::PlannerTerminationCondition &ptc)
    {
        checkValidity();
        Impl &m = *impl_;
        m.solveStart = std::chrono::steady_clock::now();

        if (!m.seeded)
        {
            if (m.seed != 0)
            {
                m.rng.setLocalSeed(m.seed);
                SamplerSeeder::reseed(*m.spatialSampler, m.seed + 1u);
            }
            m.seeded = true;
        }

        auto *goal = dynamic_cast<ob::GoalSampleableRegion *>(pdef_->getGoal().get());
        if (goal == nullptr)
        {
            OMPL_ERROR("%s: the goal must be a GoalSampleableRegion (e.g. GoalState or ompl_st::TimedGoal)",
                       getName().c_str());
            return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
        }

        while (const ob::State *st = pis_.nextStart())
        {
            Impl::Vertex *v = m.newVertex(st, false);
            m.startTree.roots.push_back(v);
            m.startTree.add(v);
        }
        if (m.startTree.roots.empty())
        {
            OMPL_ERROR("%s: there are no valid start states", getName().c_str());
            return ob::PlannerStatus::INVALID_START;
        }
        m.startTime = kInf;
        for (auto *r : m.startTree.roots)
            m.startTime = std::min(m.startTime, r->time);
        if (m.history.empty())
            m.bestArrival = kInf;
        m.updateBounds();

        ob::State *sample = si_->allocState();
        ob::State *scratch = si_->allocState();
        ob::State *goalScratch = si_->allocState();
        Impl::Tree *treeA = &m.startTree;
        Impl::Tree *treeB = &m.goalTree;
        const bool hadSolution = std::isfinite(m.bestArrival);
        const std::size_t historyBefore = m.history.size();
        m.iterations = 0;
        m.certificationRejections = 0;
        m.earlyStops = 0;
        m.freeGoalScans();  // the start may have changed

        while (!ptc)
        {
            ++m.iterations;
            // update_bounds: a new batch of goal times when this one gave nothing.
            if (!std::isfinite(m.bestArrival) && ++m.iterationsInBatch >= m.batchLength())
            {
                m.iterationsInBatch = 0;
                if (m.timeUpper < m.goalWindowHi())
                    ++m.batch;
                m.updateBounds();
            }
            if (m.goalTree.roots.empty() || m.rng.uniform01() < m.goalBias)
            {
                // A fresh goal root is the most promising target there is: let the start tree
                // try to connect to it right away (the connect step of Alg. 3 aimed at the goal).
                if (m.addGoalRoot(goalScratch) && m.connectToNewRoots)
                {
                    Impl::Vertex *root = m.goalTree.roots.back();
                    Impl::Vertex *last = nullptr;
                    if (m.connect(m.startTree, root->state, scratch, last, ptc) == Impl::Growth::Reached &&
                        last != nullptr)
                    {
                        const bool reported = m.reportSolution(last, root);
                        if ((reported && !m.optimize) || m.isProvablyOptimal())
                            break;
                    }
                }
            }
            if (m.goalTree.roots.empty())
                continue;  // nothing to connect to yet (e.g. a lazy goal sampler that is still empty)

            if (!m.sampleSpaceTime(sample))
            {
                std::swap(treeA, treeB);
                continue;
            }
            Impl::Vertex *added = nullptr;
            if (m.extend(*treeA, sample, scratch, added) != Impl::Growth::Trapped && added != nullptr)
            {
                Impl::Vertex *last = nullptr;
                if (m.connect(*treeB, added->state, scratch, last, ptc) == Impl::Growth::Reached && last != nullptr)
                {
                    Impl::Vertex *startSide = treeA->goalTree ? last : added;
                    Impl::Vertex *goalSide = treeA->goalTree ? added : last;
                    const bool reported = m.reportSolution(startSide, goalSide);
                    if ((reported && !m.optimize) || m.isProvablyOptimal())
                        break;
                }
            }
            std::swap(treeA, treeB);
        }

        si_->freeState(sample);
        si_->freeState(scratch);
        si_->freeState(goalScratch);

        const bool solvedNow = m.history.size() > historyBefore;
        OMPL_DEBUG("%s: %llu iterations, %zu + %zu vertices, best arrival %f", getName().c_str(),
                   static_cast<unsigned long long>(m.iterations), m.startTree.size(), m.goalTree.size(), m.bestArrival);
        if (solvedNow || hadSolution)
            return ob::PlannerStatus::EXACT_SOLUTION;
        return ob::PlannerStatus::TIMEOUT;
    }

    void STRRT::getPlannerData(ob::PlannerData &data) const
    {
        ob::Planner::getPlannerData(data);
        const Impl &m = *impl_;
        for (const auto *v : m.allVertices)
        {
            if (v->parent == nullptr)
            {
                if (v->goalTree)
                    data.addGoalVertex(ob::PlannerDataVertex(v->state, 2));
                else
                    data.addStartVertex(ob::PlannerDataVertex(v->state, 1));
            }
        }
        for (const auto *v : m.allVertices)
        {
            if (v->parent == nullptr)
                continue;
            const int tag = v->goalTree ? 2 : 1;
            // Edges point forward in time in both trees.
            if (v->goalTree)
                data.addEdge(ob::PlannerDataVertex(v->state, tag), ob::PlannerDataVertex(v->parent->state, tag));
            else
                data.addEdge(ob::PlannerDataVertex(v->parent->state, tag), ob::PlannerDataVertex(v->state, tag));
        }
        data.properties["iterations INTEGER"] = std::to_string(m.iterations);
        std::ostringstream best;
        best.precision(17);
        best << m.bestArrival;
        data.properties["best cost REAL"] = best.str();
    }

    void STRRT::setRange(double range)
    {
        impl_->range = range;
    }
    double STRRT::getRange() const
    {
        return impl_->range;
    }
    void STRRT::setGoalBias(double p)
    {
        impl_->goalBias = std::clamp(p, 0.0, 1.0);
    }
    double STRRT::getGoalBias() const
    {
        return impl_->goalBias;
    }
    void STRRT::setLambda(double lambda)
    {
        auto *space = dynamic_cast<SpaceTimeStateSpace *>(si_->getStateSpace().get());
        if (space == nullptr)
            throw ompl::Exception(getName() + ": lambda needs an ompl_st::SpaceTimeStateSpace");
        space->setLambda(lambda);
    }
    double STRRT::getLambda() const
    {
        auto *space = dynamic_cast<const SpaceTimeStateSpace *>(si_->getStateSpace().get());
        return space != nullptr ? space->getLambda() : 0.5;
    }
    void STRRT::setInitialTimeBoundFactor(double factor)
    {
        if (!(factor >= 1.0))
            throw ompl::Exception(getName() + ": time_bound_factor must be >= 1");
        impl_->timeBoundFactor = factor;
    }
    double STRRT::getInitialTimeBoundFactor() const
    {
        return impl_->timeBoundFactor;
    }
    void STRRT::setTimeBoundGrowth(double growth)
    {
        if (!(growth > 1.0))
            throw ompl::Exception(getName() + ": time_bound_growth must be > 1");
        impl_->timeBoundGrowth = growth;
    }
    double STRRT::getTimeBoundGrowth() const
    {
        return impl_->timeBoundGrowth;
    }
    void STRRT::setBatchSize(unsigned int iterations)
    {
        impl_->batchSize = std::max(1u, iterations);
    }
    unsigned int STRRT::getBatchSize() const
    {
        return impl_->batchSize;
    }
    void STRRT::setOptimize(bool optimize)
    {
        impl_->optimize = optimize;
    }
    bool STRRT::getOptimize() const
    {
        return impl_->optimize;
    }
    void STRRT::setRewireFactor(double factor)
    {
        impl_->rewireFactor = std::max(0.0, factor);
    }
    double STRRT::getRewireFactor() const
    {
        return impl_->rewireFactor;
    }
    void STRRT::setRetimeSolutions(bool retime)
    {
        impl_->retimeSolutions = retime;
    }
    bool STRRT::getRetimeSolutions() const
    {
        return impl_->retimeSolutions;
    }
    void STRRT::setSeed(std::uint32_t seed)
    {
        impl_->seed = seed;
        impl_->seeded = false;
    }
    std::uint32_t STRRT::getSeed() const
    {
        return impl_->seed;
    }
    void STRRT::setBatchTreeFactor(double factor)
    {
        impl_->batchTreeFactor = std::max(0.0, factor);
    }
    double STRRT::getBatchTreeFactor() const
    {
        return impl_->batchTreeFactor;
    }
    void STRRT::setSampleEarlyTimes(bool early)
    {
        impl_->sampleEarlyTimes = early;
    }
    bool STRRT::getSampleEarlyTimes() const
    {
        return impl_->sampleEarlyTimes;
    }
    void STRRT::setCertificationFactor(unsigned int factor)
    {
        impl_->certificationFactor = std::max(1u, factor);
    }
    unsigned int STRRT::getCertificationFactor() const
    {
        return impl_->certificationFactor;
    }
    void STRRT::setTimeClearance(double steps)
    {
        impl_->timeClearanceSteps = std::max(0.0, steps);
    }
    double STRRT::getTimeClearance() const
    {
        return impl_->timeClearanceSteps;
    }
    void STRRT::setRefinedRetiming(bool pieces)
    {
        impl_->refinedRetiming = pieces;
    }
    bool STRRT::getRefinedRetiming() const
    {
        return impl_->refinedRetiming;
    }
    void STRRT::setShortcutSolutions(bool shortcut)
    {
        impl_->shortcutSolutions = shortcut;
    }
    bool STRRT::getShortcutSolutions() const
    {
        return impl_->shortcutSolutions;
    }
    void STRRT::setTimeBoundProbe(double factor)
    {
        if (!(factor >= 1.0))
            throw ompl::Exception(getName() + ": time_bound_probe must be >= 1");
        impl_->timeBoundProbe = factor;
    }
    double STRRT::getTimeBoundProbe() const
    {
        return impl_->timeBoundProbe;
    }
    void STRRT::setShortcutCandidates(unsigned int candidates)
    {
        impl_->shortcutCandidates = std::max(1u, candidates);
    }
    unsigned int STRRT::getShortcutCandidates() const
    {
        return impl_->shortcutCandidates;
    }
    void STRRT::setStopSlack(double slack)
    {
        if (!(slack >= 0.0))
            throw ompl::Exception(getName() + ": stop_slack must be >= 0");
        impl_->stopSlack = slack;
    }
    double STRRT::getStopSlack() const
    {
        return impl_->stopSlack;
    }
    std::uint64_t STRRT::getEarlyStops() const
    {
        return impl_->earlyStops;
    }
    std::uint64_t STRRT::getCertificationRejections() const
    {
        return impl_->certificationRejections;
    }
    double STRRT::getBestArrivalTime() const
    {
        return impl_->bestArrival;
    }
    const std::vector<STRRT::Improvement> &STRRT::getSolutionHistory() const
    {
        return impl_->history;
    }
    std::uint64_t STRRT::getIterations() const
    {
        return impl_->iterations;
    }
    std::size_t STRRT::getStartTreeSize() const
    {
        return impl_->startTree.size();
    }
    std::size_t STRRT::getGoalTreeSize() const
    {
        return impl_->goalTree.size();
    }
    double STRRT::getCurrentTimeBound() const
    {
        return impl_->timeUpper;
    }
}  // namespace ompl_st
