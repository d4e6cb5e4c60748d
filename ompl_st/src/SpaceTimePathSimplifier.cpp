// SPDX-License-Identifier: BSD-3-Clause
#include "ompl_st/SpaceTimePathSimplifier.h"

#include "ompl_st/SpaceTimeMotionValidator.h"

#include <ompl/util/Exception.h>

#include <algorithm>
#include <cmath>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_st
{
    SpaceTimePathSimplifier::SpaceTimePathSimplifier(ob::SpaceInformationPtr si, std::uint32_t seed)
      : si_(std::move(si))
    {
        space_ = dynamic_cast<const SpaceTimeStateSpace *>(si_->getStateSpace().get());
        if (space_ == nullptr)
            throw ompl::Exception("SpaceTimePathSimplifier needs an ompl_st::SpaceTimeStateSpace");
        if (seed != 0)
            rng_.setLocalSeed(seed);
    }

    double SpaceTimePathSimplifier::arrivalTime(const og::PathGeometric &path)
    {
        if (path.getStateCount() == 0)
            return std::numeric_limits<double>::quiet_NaN();
        return SpaceTimeStateSpace::getStateTime(path.getState(path.getStateCount() - 1));
    }

    unsigned int SpaceTimePathSimplifier::shortcut(og::PathGeometric &path, std::size_t fixedPrefix,
                                                   unsigned int attempts, unsigned int certifyFactor) const
    {
        std::vector<ob::State *> &states = path.getStates();
        // The last fixed state may start a shortcut: only the motions after it are free.
        const std::size_t first = fixedPrefix > 0 ? fixedPrefix - 1 : 0;
        if (states.size() < first + 3)
            return 0;
        if (attempts == 0)
            attempts = 10u * static_cast<unsigned int>(states.size());
        ob::State *a = si_->allocState();
        ob::State *b = si_->allocState();
        unsigned int applied = 0;
        for (unsigned int k = 0; k < attempts; ++k)
        {
            const std::size_t segments = states.size() - 1;
            if (segments < first + 2)
                break;
            // Two points on two different free segments (Geraerts & Overmars' partial shortcut):
            // point A on segment ia, point B on segment ib > ia.
            std::size_t ia =
                static_cast<std::size_t>(rng_.uniformInt(static_cast<int>(first), static_cast<int>(segments - 1)));
            std::size_t ib =
                static_cast<std::size_t>(rng_.uniformInt(static_cast<int>(first), static_cast<int>(segments - 1)));
            if (ia == ib)
                continue;
            if (ia > ib)
                std::swap(ia, ib);
            // A may sit on the start of its segment (keeps that state) but not on the fixed state
            // itself when ia == first and first is fixed; both cases keep states[ia] unchanged.
            const double ua = rng_.uniform01();
            const double ub = rng_.uniform01();
            space_->interpolate(states[ia], states[ia + 1], ua, a);
            space_->interpolate(states[ib], states[ib + 1], ub, b);
            if (!si_->checkMotion(a, b) || (certifyFactor > 1u && !checkRefined(a, b, certifyFactor)))
                continue;
            // Replace states ia+1 .. ib by A, B.
            std::vector<ob::State *> replacement;
            replacement.reserve(states.size());
            for (std::size_t i = 0; i <= ia; ++i)
                replacement.push_back(states[i]);
            replacement.push_back(si_->cloneState(a));
            replacement.push_back(si_->cloneState(b));
            for (std::size_t i = ib + 1; i < states.size(); ++i)
                replacement.push_back(states[i]);
            for (std::size_t i = ia + 1; i <= ib; ++i)
                si_->freeState(states[i]);
            states.swap(replacement);
            ++applied;
        }
        si_->freeState(a);
        si_->freeState(b);
        removeRedundantStates(path, fixedPrefix);
        return applied;
    }

    unsigned int SpaceTimePathSimplifier::removeRedundantStates(og::PathGeometric &path, std::size_t fixedPrefix) const
    {
        std::vector<ob::State *> &states = path.getStates();
        unsigned int removed = 0;
        ob::State *onLine = si_->allocState();
        const double tolerance = 1e-9 * std::max(1.0, space_->getMaximumExtent());
        std::size_t i = std::max<std::size_t>(fixedPrefix, 1);
        while (i < states.size())
        {
            const ob::State *prev = states[i - 1];
            const bool duplicate = space_->symmetricDistance(prev, states[i]) <= tolerance;
            bool collinear = false;
            if (!duplicate && i + 1 < states.size())
            {
                // Is state i where the straight space-time motion prev -> next is at time t_i?
                const double t0 = SpaceTimeStateSpace::getStateTime(prev);
                const double t2 = SpaceTimeStateSpace::getStateTime(states[i + 1]);
                const double t1 = SpaceTimeStateSpace::getStateTime(states[i]);
                if (t2 > t0)
                {
                    space_->interpolate(prev, states[i + 1], (t1 - t0) / (t2 - t0), onLine);
                    collinear = space_->symmetricDistance(onLine, states[i]) <= tolerance &&
                                si_->checkMotion(prev, states[i + 1]);
                }
            }
            // A duplicate of the final state must keep the later copy (the path's end).
            if ((duplicate && i + 1 < states.size()) || collinear)
            {
                si_->freeState(states[i]);
                states.erase(states.begin() + static_cast<std::ptrdiff_t>(i));
                ++removed;
            }
            else if (duplicate && i - 1 >= fixedPrefix)
            {
                si_->freeState(states[i - 1]);
                states.erase(states.begin() + static_cast<std::ptrdiff_t>(i - 1));
                ++removed;
            }
            else
                ++i;
        }
        si_->freeState(onLine);
        return removed;
    }

    bool SpaceTimePathSimplifier::retimeToEarliestArrival(og::PathGeometric &path, std::size_t fixedPrefix,
                                                          const GoalCheck &isGoal,
                                                          unsigned int candidatesPerState) const
    {
        RetimeOptions options;
        options.candidatesPerState = candidatesPerState;
        return retimeToEarliestArrival(path, fixedPrefix, isGoal, options);
    }

    bool SpaceTimePathSimplifier::checkRefined(const ob::State *a, const ob::State *b, unsigned int factor,
                                               double clearance) const
    {
        if (factor <= 1u && !(clearance > 0.0))
            return si_->checkMotion(a, b);
        if (const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(si_->getMotionValidator().get()))
            return mv->checkMotionRefined(a, b, factor, clearance);
        return si_->checkMotion(a, b);
    }

    bool SpaceTimePathSimplifier::checkBeyondCoarse(const ob::State *a, const ob::State *b, unsigned int factor,
                                                    double clearance) const
    {
        if (factor > 1u)
            return checkRefined(a, b, factor, clearance);
        if (!(clearance > 0.0))
            return true;
        if (const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(si_->getMotionValidator().get()))
            return mv->checkMotionShifted(a, b, clearance);
        return true;
    }

    void SpaceTimePathSimplifier::subdivide(std::vector<ob::State *> &states, std::size_t firstFree,
                                            double maxPieceLength, bool onlyWhereSlow) const
    {
        std::vector<ob::State *> cut;
        cut.reserve(states.size());
        for (std::size_t k = 0; k < states.size(); ++k)
        {
            if (k >= firstFree)
            {
                const double d = space_->spaceDistance(states[k - 1], states[k]);
                const double duration =
                    SpaceTimeStateSpace::getStateTime(states[k]) - SpaceTimeStateSpace::getStateTime(states[k - 1]);
                const bool slow = duration > space_->minTravelTime(states[k - 1], states[k]) * (1.0 + 1e-6) + 1e-12;
                const double pieces = onlyWhereSlow && !slow ? 1.0 : std::min(1e4, std::ceil(d / maxPieceLength));
                for (double j = 1.0; j < pieces; j += 1.0)
                {
                    ob::State *mid = si_->allocState();
                    space_->interpolate(states[k - 1], states[k], j / pieces, mid);
                    cut.push_back(mid);
                }
            }
            cut.push_back(states[k]);
        }
        states.swap(cut);
    }

    double SpaceTimePathSimplifier::timeStep() const
    {
        if (const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(si_->getMotionValidator().get()))
            return mv->getTimeResolution();
        return space_->getSpaceComponentSpace()->getLongestValidSegmentLength() / space_->getVMax();
    }

    bool SpaceTimePathSimplifier::retimeToEarliestArrival(og::PathGeometric &path, std::size_t fixedPrefix,
                                                          const GoalCheck &isGoal, const RetimeOptions &options) const
    {
        std::vector<ob::State *> &states = path.getStates();
        if (states.size() < 2)
            return false;
        if (options.waits)
            return retimeWithWaits(path, fixedPrefix, isGoal, options);
        const double before = arrivalTime(path);
        const unsigned int candidatesPerState = std::max(1u, options.candidatesPerState);
        if (options.maxPieceLength > 0.0)
            subdivide(states, std::max<std::size_t>(fixedPrefix, 1), options.maxPieceLength);
        double margin = 0.0;
        if (options.marginSteps > 0.0)
        {
            const auto *mv = dynamic_cast<const SpaceTimeMotionValidator *>(si_->getMotionValidator().get());
            const double step =
                mv != nullptr ? mv->getTimeResolution()
                              : space_->getSpaceComponentSpace()->getLongestValidSegmentLength() / space_->getVMax();
            margin = options.marginSteps * step;
        }
        ob::State *candidate = si_->allocState();
        // A time for state k: valid, both motions valid (coarse, then refined), the goal check for
        // the last state.
        auto acceptable = [&](std::size_t k, double t, bool refine) {
            const ob::State *prev = states[k - 1];
            si_->copyState(candidate, states[k]);
            SpaceTimeStateSpace::setStateTime(candidate, t);
            if (!si_->isValid(candidate) || !si_->checkMotion(prev, candidate))
                return false;
            const bool last = k + 1 == states.size();
            if (last ? (isGoal && !isGoal(candidate)) : !si_->checkMotion(candidate, states[k + 1]))
                return false;
            if (refine && options.certifyFactor > 1u &&
                (!checkRefined(prev, candidate, options.certifyFactor) ||
                 (!last && !checkRefined(candidate, states[k + 1], options.certifyFactor))))
                return false;
            return true;
        };
        for (std::size_t k = std::max<std::size_t>(fixedPrefix, 1); k < states.size(); ++k)
        {
            const ob::State *prev = states[k - 1];
            const double tOld = SpaceTimeStateSpace::getStateTime(states[k]);
            const double earliest = SpaceTimeStateSpace::getStateTime(prev) + space_->minTravelTime(prev, states[k]);
            if (!(earliest < tOld - 1e-12))
                continue;
            // Scan candidate times from the earliest upwards: validity is not monotone in time
            // (an obstacle may pass), so the first valid candidate is the earliest we can certify.
            for (unsigned int c = 0; c < candidatesPerState; ++c)
            {
                const double tc = earliest + (tOld - earliest) * static_cast<double>(c) / candidatesPerState;
                // The earliest reachable time itself is set by the velocity limit, not by an
                // obstacle: no margin and no search for a boundary (margins would otherwise add up
                // along the path).
                const bool boundary = c > 0 && (margin > 0.0 || options.bisectionSteps > 0);
                if (!boundary)
                {
                    if (!acceptable(k, tc, true))
                        continue;
                    si_->copyState(states[k], candidate);  // acceptable() left the state at time tc in it
                    break;
                }
                // A candidate after one that failed is the first to pass just past where the check
                // stops seeing an obstacle. Bisection between the two finds that place more
                // closely; the state then goes a margin later (kept below its current time), and
                // that time has to pass the refined check too.
                if (!acceptable(k, tc, false))
                    continue;
                double lo = earliest + (tOld - earliest) * static_cast<double>(c - 1) / candidatesPerState;
                double hi = tc;
                for (unsigned int b = 0; b < options.bisectionSteps; ++b)
                {
                    const double mid = 0.5 * (lo + hi);
                    (acceptable(k, mid, false) ? hi : lo) = mid;
                }
                bool accepted = false;
                for (const double passing : {hi, tc})
                {
                    const double t = std::min(passing + margin, tOld);
                    if (t < tOld && acceptable(k, t, true))
                    {
                        si_->copyState(states[k], candidate);
                        accepted = true;
                        break;
                    }
                    if (passing == tc)
                        break;
                }
                if (accepted || !(std::min(tc + margin, tOld) < tOld))
                    break;  // moved, or no earlier time left: the state keeps its time
            }
        }
        si_->freeState(candidate);
        removeRedundantStates(path, fixedPrefix);
        return arrivalTime(path) < before;
    }

    bool SpaceTimePathSimplifier::retimeWithWaits(og::PathGeometric &path, std::size_t fixedPrefix,
                                                  const GoalCheck &isGoal, const RetimeOptions &options) const
    {
        const og::PathGeometric original(path);
        std::vector<ob::State *> &states = path.getStates();
        const double before = arrivalTime(path);
        const unsigned int candidatesPerState = std::max(1u, options.candidatesPerState);
        const std::size_t firstFree = std::min(std::max<std::size_t>(fixedPrefix, 1), states.size());
        if (options.maxPieceLength > 0.0)
            subdivide(states, firstFree, options.maxPieceLength, options.piecesOnlyWhereSlow);
        // The margin is a temporal clearance here: every motion that changes must also pass with
        // all its times shifted by +-margin (SpaceTimeMotionValidator::checkMotionRefined).
        const double margin = options.marginSteps > 0.0 ? options.marginSteps * timeStep() : 0.0;
        const bool refineOn = options.certifyFactor > 1u || margin > 0.0;
        ob::State *candidate = si_->allocState();
        ob::State *wait = si_->allocState();
        // Output: the fixed prefix, then every free state (at its new time or its old one), each
        // possibly preceded by a wait at its predecessor's configuration.
        std::vector<ob::State *> out(states.begin(), states.begin() + static_cast<std::ptrdiff_t>(firstFree));
        bool previousMoved = false;
        bool failed = false;
        for (std::size_t k = firstFree; k < states.size() && !failed; ++k)
        {
            const ob::State *prev = out.back();
            const bool last = k + 1 == states.size();
            const ob::State *next = last ? nullptr : states[k + 1];
            const double tPrev = SpaceTimeStateSpace::getStateTime(prev);
            const double tOld = SpaceTimeStateSpace::getStateTime(states[k]);
            const double travel = space_->minTravelTime(prev, states[k]);
            const double earliest = tPrev + travel;
            bool useWait = false;
            // State k at time t, reached from prev either by one motion (slower than full speed
            // when t is later than the earliest time) or by waiting at prev's configuration until
            // t - travel and then going at full speed: the wait may be what gets a robot past a
            // door that opens late. The next motion (to state k + 1 at its old time) is checked
            // at the validator's resolution here and finer once state k + 1 is settled.
            auto tryTime = [&](double t, bool refine) {
                si_->copyState(candidate, states[k]);
                SpaceTimeStateSpace::setStateTime(candidate, t);
                if (!si_->isValid(candidate))
                    return false;
                // The motion from prev first (it fails most often, and cheaply when it does), the
                // motion on to state k + 1 only once one way to get there passed.
                const bool refined = refine && refineOn;
                useWait = false;
                bool reached = si_->checkMotion(prev, candidate) &&
                               (!refined || checkBeyondCoarse(prev, candidate, options.certifyFactor, margin));
                if (!reached)
                {
                    const double depart = t - travel;
                    if (!(depart > tPrev))
                        return false;
                    si_->copyState(wait, prev);
                    SpaceTimeStateSpace::setStateTime(wait, depart);
                    reached = si_->isValid(wait) && si_->checkMotion(wait, candidate) && si_->checkMotion(prev, wait) &&
                              (!refined || (checkBeyondCoarse(wait, candidate, options.certifyFactor, margin) &&
                                            checkBeyondCoarse(prev, wait, options.certifyFactor, margin)));
                    if (!reached)
                        return false;
                    useWait = true;
                }
                return last ? (!isGoal || isGoal(candidate)) : si_->checkMotion(candidate, next);
            };
            bool accepted = false;
            if (earliest < tOld - 1e-12)
            {
                for (unsigned int c = 0; c < candidatesPerState && !accepted; ++c)
                {
                    const double tc = earliest + (tOld - earliest) * static_cast<double>(c) / candidatesPerState;
                    if (c == 0 || (margin <= 0.0 && options.bisectionSteps == 0))
                    {
                        accepted = tryTime(tc, true);
                        continue;
                    }
                    // A candidate after one that failed passes just past where the check stops
                    // seeing an obstacle: bisect for that place, then take the first of a few times
                    // after it that passes the refined check with its temporal clearance.
                    if (!tryTime(tc, false))
                        continue;
                    double lo = earliest + (tOld - earliest) * static_cast<double>(c - 1) / candidatesPerState;
                    double hi = tc;
                    for (unsigned int b = 0; b < options.bisectionSteps; ++b)
                    {
                        const double mid = 0.5 * (lo + hi);
                        (tryTime(mid, false) ? hi : lo) = mid;
                    }
                    for (const double t : {hi, hi + margin, hi + 2.0 * margin, tc, tc + margin, tc + 2.0 * margin})
                        if (t < tOld && tryTime(t, true))
                        {
                            accepted = true;
                            break;
                        }
                }
            }
            if (accepted)
            {
                if (useWait)
                    out.push_back(si_->cloneState(wait));
                si_->copyState(states[k], candidate);
                out.push_back(states[k]);
                previousMoved = true;
                continue;
            }
            // State k keeps its time; the motion to it changed if its predecessor moved.
            if (previousMoved && refineOn && !checkBeyondCoarse(prev, states[k], options.certifyFactor, margin))
                failed = true;
            out.push_back(states[k]);
            previousMoved = false;
        }
        si_->freeState(candidate);
        si_->freeState(wait);
        if (failed)
        {
            // out holds states[0..k] and new waits; states holds every original pointer once.
            for (ob::State *st : out)
                if (std::find(states.begin(), states.end(), st) == states.end())
                    si_->freeState(st);
            path = original;
            return false;
        }
        states.swap(out);
        removeRedundantStates(path, fixedPrefix);
        return arrivalTime(path) < before;
    }

    bool SpaceTimePathSimplifier::isValid(const og::PathGeometric &path) const
    {
        for (std::size_t i = 0; i < path.getStateCount(); ++i)
        {
            if (!si_->isValid(path.getState(i)))
                return false;
            if (i > 0 && !si_->checkMotion(path.getState(i - 1), path.getState(i)))
                return false;
        }
        return true;
    }

    bool SpaceTimePathSimplifier::isValidRefined(const og::PathGeometric &path, unsigned int factor,
                                                 double clearance) const
    {
        for (std::size_t i = 0; i < path.getStateCount(); ++i)
        {
            if (!si_->isValid(path.getState(i)))
                return false;
            if (i > 0 && !checkRefined(path.getState(i - 1), path.getState(i), factor, clearance))
                return false;
        }
        return true;
    }
}  // namespace ompl_st
