// SPDX-License-Identifier: BSD-3-Clause
// Small helpers shared by the ompl_st unit tests (header only, not a test unit itself).
#pragma once

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ompl_st/SpaceTimeStateSpace.h"

namespace st_test
{
    namespace ob = ompl::base;
    namespace og = ompl::geometric;

    inline constexpr double kInf = std::numeric_limits<double>::infinity();

    /** \brief R^n with every coordinate in [lo, hi]. */
    inline std::shared_ptr<ob::RealVectorStateSpace> realSpace(unsigned int n, double lo, double hi)
    {
        auto rv = std::make_shared<ob::RealVectorStateSpace>(n);
        rv->setBounds(lo, hi);
        return rv;
    }

    /** \brief Writes {q..., t} (ScopedState index order: [0..n-1] space, [n] time) into \a s. */
    inline void setValues(const ob::StateSpace &space, ob::State *s, const std::vector<double> &values)
    {
        space.copyFromReals(s, values);
    }

    /** \brief A newly allocated state of \a si with values {q..., t}; caller frees it. */
    inline ob::State *allocState(const ob::SpaceInformationPtr &si, const std::vector<double> &values)
    {
        ob::State *s = si->allocState();
        si->getStateSpace()->copyFromReals(s, values);
        return s;
    }

    inline std::vector<double> reals(const ob::StateSpace &space, const ob::State *s)
    {
        std::vector<double> out;
        space.copyToReals(out, s);
        return out;
    }

    inline double timeOf(const ob::State *s)
    {
        return ompl_st::SpaceTimeStateSpace::getStateTime(s);
    }

    /** \brief A path through the listed {q..., t} waypoints. */
    inline og::PathGeometric makePath(const ob::SpaceInformationPtr &si, const std::vector<std::vector<double>> &pts)
    {
        og::PathGeometric path(si);
        ob::State *s = si->allocState();
        for (const auto &p : pts)
        {
            si->getStateSpace()->copyFromReals(s, p);
            path.append(s);
        }
        si->freeState(s);
        return path;
    }

    /** \brief Sum of the spatial (d_Q) lengths of the segments of a space-time path. */
    inline double spatialLength(const ompl_st::SpaceTimeStateSpace &space, const og::PathGeometric &path)
    {
        double len = 0.0;
        for (std::size_t i = 1; i < path.getStateCount(); ++i)
            len += space.spaceDistance(path.getState(i - 1), path.getState(i));
        return len;
    }

    /** \brief True iff the two states' values are bit-identical. */
    inline bool bitIdentical(const ob::StateSpace &space, const ob::State *a, const ob::State *b)
    {
        const std::vector<double> ra = reals(space, a), rb = reals(space, b);
        return ra.size() == rb.size() && std::memcmp(ra.data(), rb.data(), ra.size() * sizeof(double)) == 0;
    }

    inline std::string describe(const ob::StateSpace &space, const og::PathGeometric &path)
    {
        std::string out;
        for (std::size_t i = 0; i < path.getStateCount(); ++i)
        {
            out += "  [" + std::to_string(i) + "]";
            for (double v : reals(space, path.getState(i)))
                out += " " + std::to_string(v);
            out += "\n";
        }
        return out;
    }

    /** \brief Independent check of a (possibly partial) path against a ground-truth predicate
        free(q, t): time non-decreasing, per-dimension speed <= vmax * (1 + 1e-6) (real coordinates
        only), free on states interpolated linearly every \a step in time and in every coordinate.
        Returns an empty string when valid, a reason otherwise. */
    inline std::string checkPathDense(const og::PathGeometric &path, const std::vector<double> &vmax,
                                      const std::function<bool(const std::vector<double> &, double)> &free,
                                      double step = 1e-3)
    {
        const ob::StateSpace &space = *path.getSpaceInformation()->getStateSpace();
        for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i)
        {
            const std::vector<double> a = reals(space, path.getState(i)), b = reals(space, path.getState(i + 1));
            const std::size_t n = a.size() - 1;
            const double dt = b[n] - a[n];
            if (dt < 0.0)
                return "time goes backwards at segment " + std::to_string(i);
            double maxDelta = std::abs(dt);
            for (std::size_t k = 0; k < n; ++k)
            {
                const double dq = std::abs(b[k] - a[k]);
                maxDelta = std::max(maxDelta, dq);
                if (dq > vmax[k] * dt * (1.0 + 1e-6) + 1e-12)
                    return "velocity limit of dimension " + std::to_string(k) + " violated at segment " +
                           std::to_string(i);
            }
            const auto steps = static_cast<std::size_t>(std::ceil(maxDelta / step));
            std::vector<double> q(n);
            for (std::size_t j = 0; j <= std::max<std::size_t>(steps, 1); ++j)
            {
                const double f = steps == 0 ? 0.0 : static_cast<double>(j) / static_cast<double>(steps);
                for (std::size_t k = 0; k < n; ++k)
                    q[k] = a[k] + f * (b[k] - a[k]);
                const double t = a[n] + f * dt;
                if (!free(q, t))
                    return "collision at segment " + std::to_string(i) + " fraction " + std::to_string(f) +
                           " (t = " + std::to_string(t) + ")";
            }
        }
        return {};
    }
}  // namespace st_test
