// SPDX-License-Identifier: BSD-3-Clause
#include "ompl_st/SpaceTimeMotionValidator.h"

#include <ompl/util/Exception.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <utility>
#include <vector>

namespace ob = ompl::base;

namespace ompl_st
{
    namespace
    {
        /** visit(j) for the interior indices j of 0..n in bisection order (midpoints first: a
            collision is usually found with fewer checks than by a sweep), each exactly once,
            until visit returns false; false then. */
        template <typename Visit>
        bool forEachBisection(unsigned int n, Visit &&visit)
        {
            std::deque<std::pair<unsigned int, unsigned int>> pending;
            pending.emplace_back(0u, n);
            while (!pending.empty())
            {
                const auto [lo, hi] = pending.front();
                pending.pop_front();
                if (hi - lo < 2)
                    continue;
                const unsigned int mid = lo + (hi - lo) / 2;
                if (!visit(mid))
                    return false;
                pending.emplace_back(lo, mid);
                pending.emplace_back(mid, hi);
            }
            return true;
        }
    }  // namespace

    SpaceTimeMotionValidator::SpaceTimeMotionValidator(const ob::SpaceInformationPtr &si) : ob::MotionValidator(si)
    {
        init();
    }

    SpaceTimeMotionValidator::SpaceTimeMotionValidator(ob::SpaceInformation *si) : ob::MotionValidator(si)
    {
        init();
    }

    void SpaceTimeMotionValidator::init()
    {
        stSpace_ = dynamic_cast<const SpaceTimeStateSpace *>(si_->getStateSpace().get());
        if (stSpace_ == nullptr)
            throw ompl::Exception("SpaceTimeMotionValidator needs an ompl_st::SpaceTimeStateSpace, got " +
                                  si_->getStateSpace()->getName());
    }

    SpaceTimeMotionValidator::~SpaceTimeMotionValidator()
    {
        for (ob::State *state : workerStates_)
            if (state != nullptr)
                si_->freeState(state);
    }

    void SpaceTimeMotionValidator::setParallelChecks(ParallelChecks checks)
    {
        parallel_ = std::move(checks);
        if (!hasParallelChecks())
            parallel_ = ParallelChecks{};
        parallel_.minStates = std::max(2u, parallel_.minStates);
        if (workerStates_.size() < parallel_.checkers.size())
            workerStates_.resize(parallel_.checkers.size(), nullptr);
    }

    std::size_t SpaceTimeMotionValidator::parallelFirstInvalid(const ob::State *s1, const ob::State *s2, unsigned int n,
                                                               const std::vector<unsigned int> &order, bool firstOnly,
                                                               bool exactEnd) const
    {
        const std::size_t workers = parallel_.checkers.size();
        for (std::size_t w = 0; w < workers; ++w)
            if (workerStates_[w] == nullptr)
                workerStates_[w] = si_->allocState();
        // Each call takes the next kClaim k's in order and checks them one by one; it stops at a
        // k past the smallest invalid one found so far (any one, when only the verdict counts),
        // so every k before the smallest invalid one is checked and that one is the k a
        // sequential pass would find first, whichever worker checks what. Claiming several at a
        // time: one claim per state made the workers pass the counter's cache line back and
        // forth at every state (measured 2026-12-25, 327854a, wall m = 10: ~4 % of both threads'
        // samples on the claim's locked add).
        constexpr std::size_t kClaim = 4;
        alignas(64) std::atomic<std::size_t> next{0};
        alignas(64) std::atomic<std::size_t> firstInvalid{order.size()};
        const std::function<void(unsigned int)> job = [&](unsigned int w) {
            ob::State *test = workerStates_[w];
            const ob::StateValidityCheckerFn &valid = parallel_.checkers[w];
            while (true)
            {
                const std::size_t claimed = next.fetch_add(kClaim, std::memory_order_relaxed);
                for (std::size_t k = claimed; k < claimed + kClaim; ++k)
                {
                    const std::size_t known = firstInvalid.load(std::memory_order_relaxed);
                    if (k >= order.size() || k > known || (!firstOnly && known < order.size()))
                        return;
                    // The end state itself where the sequential check tests s2 (interpolating to
                    // fraction 1 may round it off by an ulp, and an ulp can decide a grazing
                    // contact).
                    if (exactEnd && order[k] == n)
                        si_->copyState(test, s2);
                    else
                        stSpace_->interpolate(s1, s2, static_cast<double>(order[k]) / n, test);
                    if (!valid(test))
                    {
                        std::size_t seen = firstInvalid.load(std::memory_order_relaxed);
                        while (k < seen && !firstInvalid.compare_exchange_weak(seen, k, std::memory_order_relaxed))
                        {}
                    }
                }
            }
        };
        parallel_.run(job);
        return firstInvalid.load();
    }

    void SpaceTimeMotionValidator::setTimeResolution(double dt)
    {
        timeResolution_ = dt > 0.0 ? dt : 0.0;
    }

    void SpaceTimeMotionValidator::setMaxObstacleSpeed(double u)
    {
        obstacleSpeed_ = u > 0.0 && std::isfinite(u) ? u : 0.0;
    }

    double SpaceTimeMotionValidator::getMaxObstacleSpeed() const
    {
        return obstacleSpeed_;
    }

    double SpaceTimeMotionValidator::getTimeResolution() const
    {
        if (timeResolution_ > 0.0)
            return timeResolution_;
        // The time in which an obstacle moving at the declared speed (default: the robot's own
        // smallest speed limit) crosses one spatial checking segment. Evaluated lazily because the
        // checking resolution may change after construction.
        const double segment = stSpace_->getSpaceComponentSpace()->getLongestValidSegmentLength();
        return segment / (obstacleSpeed_ > 0.0 ? obstacleSpeed_ : stSpace_->getVMax());
    }

    unsigned int SpaceTimeMotionValidator::segmentCount(const ob::State *a, const ob::State *b) const
    {
        const unsigned int spatial = stSpace_->getSpaceComponentSpace()->validSegmentCount(
            SpaceTimeStateSpace::getSpaceComponent(a), SpaceTimeStateSpace::getSpaceComponent(b));
        const double dt = std::abs(SpaceTimeStateSpace::getStateTime(b) - SpaceTimeStateSpace::getStateTime(a));
        const double temporal = std::ceil(dt / getTimeResolution());
        const double n = std::max({1.0, static_cast<double>(spatial), temporal});
        // Guard against absurd counts (e.g. a huge wait at a tiny resolution).
        return static_cast<unsigned int>(std::min(n, 1e7));
    }

    const std::vector<unsigned int> &SpaceTimeMotionValidator::bisectionOrder(unsigned int n, bool withEnd) const
    {
        std::vector<unsigned int> &order = orderScratch_;
        order.clear();
        if (withEnd)
            order.push_back(n);
        forEachBisection(n, [&order](unsigned int j) {
            order.push_back(j);
            return true;
        });
        return order;
    }

    bool SpaceTimeMotionValidator::checkMotion(const ob::State *s1, const ob::State *s2) const
    {
        if (!stSpace_->isReachable(s1, s2))
        {
            invalid_++;
            return false;
        }
        const unsigned int n = segmentCount(s1, s2);
        bool ok = false;
        if (hasParallelChecks() && !clearance_ && n >= parallel_.minStates)
            // The end state shared out with the others: the verdict is the same.
            ok = parallelFirstInvalid(s1, s2, n, bisectionOrder(n, true), false, true) == orderScratch_.size();
        else
            ok = si_->isValid(s2) && checkInterpolated(s1, s2, n);
        if (ok)
            valid_++;
        else
            invalid_++;
        return ok;
    }

    bool SpaceTimeMotionValidator::checkMotionRefined(const ob::State *s1, const ob::State *s2, unsigned int factor,
                                                      double timeClearance) const
    {
        if (factor <= 1u && !(timeClearance > 0.0))
            return checkMotion(s1, s2);
        if (!stSpace_->isReachable(s1, s2) || !si_->isValid(s2))
        {
            invalid_++;
            return false;
        }
        const double n =
            std::min(1e8, static_cast<double>(segmentCount(s1, s2)) * static_cast<double>(std::max(1u, factor)));
        // The shifted checks first: at the validator's resolution they cost 1/factor of the fine
        // grid each, and they are what fails near an event in time.
        const bool ok = (!(timeClearance > 0.0) || shiftedPass(s1, s2, timeClearance)) &&
                        checkInterpolated(s1, s2, static_cast<unsigned int>(n));
        if (ok)
            valid_++;
        else
            invalid_++;
        return ok;
    }

    bool SpaceTimeMotionValidator::checkMotionShifted(const ob::State *s1, const ob::State *s2,
                                                      double timeClearance) const
    {
        const bool ok = !(timeClearance > 0.0) || shiftedPass(s1, s2, timeClearance);
        if (ok)
            valid_++;
        else
            invalid_++;
        return ok;
    }

    bool SpaceTimeMotionValidator::shiftedPass(const ob::State *s1, const ob::State *s2, double timeClearance) const
    {
        const double t1 = SpaceTimeStateSpace::getStateTime(s1), t2 = SpaceTimeStateSpace::getStateTime(s2);
        const bool bounded = stSpace_->isTimeBounded();
        ob::State *a = si_->cloneState(s1);
        ob::State *b = si_->cloneState(s2);
        bool ok = true;
        for (const double shift : {-timeClearance, timeClearance})
        {
            if (bounded && (t1 + shift < stSpace_->getMinTime() || t2 + shift > stSpace_->getMaxTime()))
                continue;
            SpaceTimeStateSpace::setStateTime(a, t1 + shift);
            SpaceTimeStateSpace::setStateTime(b, t2 + shift);
            if (!si_->isValid(a) || !si_->isValid(b) || !checkInterpolated(a, b, segmentCount(a, b)))
            {
                ok = false;
                break;
            }
        }
        si_->freeState(a);
        si_->freeState(b);
        return ok;
    }

    void SpaceTimeMotionValidator::setClearance(ClearanceFunction clearance)
    {
        clearance_ = std::move(clearance);
    }

    double SpaceTimeMotionValidator::getClearanceSpeed() const
    {
        return obstacleSpeed_ > 0.0 ? obstacleSpeed_ : stSpace_->getVMax();
    }

    bool SpaceTimeMotionValidator::checkWithClearance(const ob::State *s1, const ob::State *s2, unsigned int n) const
    {
        // Conservative advancement on the grid of checked states, covering both ways: state j of
        // the motion is valid if it lies inside the clearance ball of a state probed before it,
        // on either side. Along the motion, states at parameters a and b are |a - b| * L apart in
        // d + u |dt|, L = d(q1, q2) + u |t2 - t1|, so a probe at index m with clearance r covers
        // the indices j with |j - m| < r n / L. The next probe goes as far past the covered part
        // as the last ball's radius (the clearance changes slowly along a motion), so that its
        // ball reaches back to the covered part; where it does not, the gap left behind is probed
        // on its own. With correct bounds this accepts exactly the motions whose grid states are
        // all valid (as checking every one would), with about half the probes of covering forwards
        // only.
        const double length = stSpace_->getSpaceComponentSpace()->distance(SpaceTimeStateSpace::getSpaceComponent(s1),
                                                                           SpaceTimeStateSpace::getSpaceComponent(s2)) +
                              getClearanceSpeed() * std::abs(SpaceTimeStateSpace::getStateTime(s2) -
                                                             SpaceTimeStateSpace::getStateTime(s1));
        ob::State *test = si_->allocState();
        bool ok = true;
        // Uncovered index ranges [lo, hi], the leftmost on top (a collision near the start of a
        // motion is found first, as by a sweep).
        std::vector<std::pair<double, double>> open;
        if (n > 1)
            open.emplace_back(1.0, static_cast<double>(n - 1));
        double reachAhead = 0.0;  // the last ball's radius in index units
        while (ok && !open.empty())
        {
            const auto [lo, hi] = open.back();
            open.pop_back();
            const double m = std::min(hi, lo + std::floor(0.9 * reachAhead));
            stSpace_->interpolate(s1, s2, m / n, test);
            // A small safety factor against rounding in the interpolation and the distance.
            const double r = clearance_(test) * (1.0 - 1e-9);
            if (r > 0.0 && std::isfinite(length) && length > 0.0)
            {
                // Covered: indices j with |j - m| / n * length < r.
                reachAhead = r * static_cast<double>(n) / length;
                const double below = std::floor(m - reachAhead) + 1.0;  // first covered index
                const double above = std::ceil(m + reachAhead) - 1.0;   // last covered index
                if (above + 1.0 <= hi)
                    open.emplace_back(std::max(above + 1.0, m + 1.0), hi);
                if (below - 1.0 >= lo)
                    open.emplace_back(lo, std::min(below - 1.0, m - 1.0));
            }
            else if (r > 0.0)
                break;  // a motion of zero length in space-time: every state is this one
            else
            {
                ok = si_->isValid(test);
                reachAhead = 0.0;
                if (m + 1.0 <= hi)
                    open.emplace_back(m + 1.0, hi);
                if (m - 1.0 >= lo)
                    open.emplace_back(lo, m - 1.0);
            }
        }
        si_->freeState(test);
        return ok;
    }

    bool SpaceTimeMotionValidator::checkInterpolated(const ob::State *s1, const ob::State *s2, unsigned int n) const
    {
        if (clearance_)
            return checkWithClearance(s1, s2, n);
        if (hasParallelChecks() && n > parallel_.minStates)
            return parallelFirstInvalid(s1, s2, n, bisectionOrder(n, false), false, false) == orderScratch_.size();
        ob::State *test = si_->allocState();
        const bool ok = forEachBisection(n, [&](unsigned int j) {
            stSpace_->interpolate(s1, s2, static_cast<double>(j) / n, test);
            return si_->isValid(test);
        });
        si_->freeState(test);
        return ok;
    }

    bool SpaceTimeMotionValidator::checkMotion(const ob::State *s1, const ob::State *s2,
                                               std::pair<ob::State *, double> &lastValid) const
    {
        if (!stSpace_->isReachable(s1, s2))
        {
            // Constant-velocity motion: if the whole motion is too fast or goes back in time, so
            // is every prefix of it; only s1 itself is valid.
            if (lastValid.first != nullptr)
                si_->copyState(lastValid.first, s1);
            lastValid.second = 0.0;
            invalid_++;
            return false;
        }
        const unsigned int n = segmentCount(s1, s2);
        if (hasParallelChecks() && n >= parallel_.minStates)
        {
            std::vector<unsigned int> &order = orderScratch_;
            order.resize(n);
            for (unsigned int j = 1; j <= n; ++j)
                order[j - 1] = j;
            const std::size_t k = parallelFirstInvalid(s1, s2, n, order, true, false);
            if (k == order.size())
            {
                valid_++;
                return true;
            }
            lastValid.second = static_cast<double>(order[k] - 1) / n;
            if (lastValid.first != nullptr)
                stSpace_->interpolate(s1, s2, lastValid.second, lastValid.first);
            invalid_++;
            return false;
        }
        ob::State *test = si_->allocState();
        for (unsigned int j = 1; j <= n; ++j)
        {
            stSpace_->interpolate(s1, s2, static_cast<double>(j) / n, test);
            if (!si_->isValid(test))
            {
                lastValid.second = static_cast<double>(j - 1) / n;
                if (lastValid.first != nullptr)
                    stSpace_->interpolate(s1, s2, lastValid.second, lastValid.first);
                si_->freeState(test);
                invalid_++;
                return false;
            }
        }
        si_->freeState(test);
        valid_++;
        return true;
    }
}  // namespace ompl_st
