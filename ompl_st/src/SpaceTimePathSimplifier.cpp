// SPDX-License-Identifier: BSD-3-Clause
#include "ompl_st/SpaceTimePathSimplifier.h"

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
                                                   unsigned int attempts) const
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
            std::size_t ia = static_cast<std::size_t>(rng_.uniformInt(static_cast<int>(first), static_cast<int>(segments - 1)));
            std::size_t ib = static_cast<std::size_t>(rng_.uniformInt(static_cast<int>(first), static_cast<int>(segments - 1)));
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
            if (!si_->checkMotion(a, b))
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
        std::vector<ob::State *> &states = path.getStates();
        if (states.size() < 2)
            return false;
        const double before = arrivalTime(path);
        candidatesPerState = std::max(1u, candidatesPerState);
        ob::State *candidate = si_->allocState();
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
                const double t = earliest + (tOld - earliest) * static_cast<double>(c) / candidatesPerState;
                si_->copyState(candidate, states[k]);
                SpaceTimeStateSpace::setStateTime(candidate, t);
                if (!si_->isValid(candidate) || !si_->checkMotion(prev, candidate))
                    continue;
                const bool last = k + 1 == states.size();
                if (last ? (isGoal && !isGoal(candidate)) : !si_->checkMotion(candidate, states[k + 1]))
                    continue;
                si_->copyState(states[k], candidate);
                break;
            }
        }
        si_->freeState(candidate);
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
}  // namespace ompl_st
