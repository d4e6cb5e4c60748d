// SPDX-License-Identifier: BSD-3-Clause
// Trajectory smoother (paper Sec. IV-C post-processing): lower acceleration cost, fixed endpoints,
// limits, validation against a state check, fallback to the original, determinism.
#include <stamp/tamp/TrajectorySmoother.h>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

using namespace stamp::tamp;
using stamp::scene::Trajectory;

namespace
{
    Eigen::VectorXd vec(double a, double b)
    {
        Eigen::VectorXd v(2);
        v << a, b;
        return v;
    }

    Trajectory makeTrajectory(const std::vector<double> &times, const std::vector<Eigen::VectorXd> &positions)
    {
        Trajectory t;
        t.times = times;
        t.positions = positions;
        return t;
    }

    /** 2-D zig-zag: x advances at 0.5 m/s, y goes up and down at 0.5 m/s, corners every 2 s. */
    Trajectory zigZag()
    {
        return makeTrajectory({0.0, 2.0, 4.0, 6.0, 8.0}, {vec(0, 0), vec(1, 1), vec(2, 0), vec(3, 1), vec(4, 0)});
    }

    JointLimits limits2d(double vmax)
    {
        JointLimits l;
        l.lower = vec(-0.5, -0.2);
        l.upper = vec(4.5, 1.2);
        l.maxVelocity = vec(vmax, vmax);
        return l;
    }

    Eigen::VectorXd at(const Trajectory &tr, double t)
    {
        if (t <= tr.times.front())
        {
            return tr.positions.front();
        }
        for (std::size_t i = 1; i < tr.times.size(); ++i)
        {
            if (t <= tr.times[i])
            {
                const double s = (t - tr.times[i - 1]) / (tr.times[i] - tr.times[i - 1]);
                return (1.0 - s) * tr.positions[i - 1] + s * tr.positions[i];
            }
        }
        return tr.positions.back();
    }

    void expectWithinLimits(const Trajectory &tr, const JointLimits &l)
    {
        for (std::size_t i = 0; i < tr.times.size(); ++i)
        {
            EXPECT_TRUE((tr.positions[i].array() >= l.lower.array()).all()) << "point " << i;
            EXPECT_TRUE((tr.positions[i].array() <= l.upper.array()).all()) << "point " << i;
            if (i > 0)
            {
                const double dt = tr.times[i] - tr.times[i - 1];
                ASSERT_GT(dt, 0.0);
                const Eigen::VectorXd v = (tr.positions[i] - tr.positions[i - 1]).cwiseAbs() / dt;
                EXPECT_TRUE((v.array() <= l.maxVelocity.array()).all())
                    << "segment " << i << " velocity " << v.transpose();
            }
        }
    }

    void expectSameEndpoints(const Trajectory &a, const Trajectory &b)
    {
        ASSERT_FALSE(a.times.empty());
        ASSERT_FALSE(b.times.empty());
        EXPECT_EQ(a.times.front(), b.times.front());
        EXPECT_EQ(a.times.back(), b.times.back());
        EXPECT_EQ(a.positions.front(), b.positions.front());
        EXPECT_EQ(a.positions.back(), b.positions.back());
    }

    void expectIdentical(const Trajectory &a, const Trajectory &b)
    {
        EXPECT_EQ(a.times, b.times);
        ASSERT_EQ(a.positions.size(), b.positions.size());
        for (std::size_t i = 0; i < a.positions.size(); ++i)
        {
            EXPECT_EQ(a.positions[i], b.positions[i]) << "point " << i;
        }
    }

    /** First time (checked every `step` s) at which the check fails, or -1. */
    double firstInvalidTime(const Trajectory &tr, const StateValidityFn &check, double step)
    {
        const double t0 = tr.times.front();
        const double t1 = tr.times.back();
        const int n = static_cast<int>(std::ceil((t1 - t0) / step));
        for (int i = 0; i <= n; ++i)
        {
            const double t = std::min(t1, t0 + step * i);
            if (!check(at(tr, t), t))
            {
                return t;
            }
        }
        return -1.0;
    }

    // An obstacle disc that the path (0,0) -> (2,1) -> (4,0) skirts: the segments pass its centre
    // at 2 / sqrt(5) = 0.894, 0.014 outside. Cutting the corner moves the path towards it.
    const Eigen::Vector2d kDiscCentre(2.0, 0.0);
    constexpr double kDiscRadius = 0.88;

    bool outsideDisc(const Eigen::VectorXd &q, double /*t*/)
    {
        return (Eigen::Vector2d(q[0], q[1]) - kDiscCentre).norm() > kDiscRadius;
    }

    Trajectory aroundDisc()
    {
        return makeTrajectory({0.0, 3.0, 6.0}, {vec(0, 0), vec(2, 1), vec(4, 0)});
    }

    bool alwaysValid(const Eigen::VectorXd & /*q*/, double /*t*/)
    {
        return true;
    }

    /** Piecewise-linear trajectory of `dof` joints like the planner's: `segments` straight moves
        of 0.5-3 s, each joint's speed at most 0.9 vmax, one in four a wait; joints start in
        [-1, 1]. */
    Trajectory randomCorners(std::size_t dof, int segments, double vmax, unsigned seed)
    {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        Trajectory tr;
        Eigen::VectorXd q(static_cast<Eigen::Index>(dof));
        for (Eigen::Index j = 0; j < q.size(); ++j)
        {
            q[j] = 2.0 * unit(rng) - 1.0;
        }
        double t = 0.0;
        tr.times.push_back(t);
        tr.positions.push_back(q);
        for (int s = 0; s < segments; ++s)
        {
            const double duration = 0.5 + 2.5 * unit(rng);
            const bool wait = unit(rng) < 0.25;
            for (Eigen::Index j = 0; j < q.size() && !wait; ++j)
            {
                q[j] += (2.0 * unit(rng) - 1.0) * 0.9 * vmax * duration;
            }
            t += duration;
            tr.times.push_back(t);
            tr.positions.push_back(q);
        }
        return tr;
    }

    /** Position bounds far from randomCorners' paths, the velocity limit vmax. */
    JointLimits wideLimits(std::size_t dof, double vmax)
    {
        JointLimits l;
        l.lower = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(dof), -1e3);
        l.upper = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(dof), 1e3);
        l.maxVelocity = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(dof), vmax);
        return l;
    }

    /** Dense reference for one joint: minimize 1/2 |D2 x + e|^2 over the interior grid values
        subject to lo <= x <= hi and |first differences| <= step, by ADMM on the split
        z = A x, A = [I; D1] (Boyd et al., Found. Trends ML 2011, Sec. 5), run to convergence with
        a dense factorization: a method independent of the smoother's interior-point solver. */
    Eigen::VectorXd denseReference(double first, double last, const Eigen::VectorXd &lo, const Eigen::VectorXd &hi,
                                   double step)
    {
        const Eigen::Index m = lo.size();
        const Eigen::Index n = m + 1;  // intervals
        Eigen::MatrixXd d2 = Eigen::MatrixXd::Zero(m, m);
        Eigen::VectorXd e = Eigen::VectorXd::Zero(m);
        for (Eigen::Index k = 0; k < m; ++k)  // row of x_{k+2} - 2 x_{k+1} + x_k (grid indices)
        {
            d2(k, k) = -2.0;
            if (k >= 1)
            {
                d2(k, k - 1) = 1.0;
            }
            else
            {
                e[k] += first;
            }
            if (k + 1 < m)
            {
                d2(k, k + 1) = 1.0;
            }
            else
            {
                e[k] += last;
            }
        }
        Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m + n, m);
        Eigen::VectorXd l(m + n), u(m + n);
        a.topRows(m).setIdentity();
        l.head(m) = lo;
        u.head(m) = hi;
        for (Eigen::Index k = 0; k < n; ++k)  // x_{k+1} - x_k (grid indices)
        {
            double fixed = 0.0;
            if (k < m)
            {
                a(m + k, k) = 1.0;
            }
            else
            {
                fixed += last;
            }
            if (k >= 1)
            {
                a(m + k, k - 1) = -1.0;
            }
            else
            {
                fixed -= first;
            }
            l[m + k] = -step - fixed;
            u[m + k] = step - fixed;
        }
        const Eigen::MatrixXd p = d2.transpose() * d2;
        const Eigen::VectorXd q = d2.transpose() * e;
        const double rho = 1.0;
        const Eigen::LDLT<Eigen::MatrixXd> solver(p + rho * a.transpose() * a);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
        Eigen::VectorXd z = Eigen::VectorXd::Zero(m + n);
        Eigen::VectorXd w = Eigen::VectorXd::Zero(m + n);
        for (int it = 0; it < 50000; ++it)
        {
            x = solver.solve(-q + rho * a.transpose() * (z - w));
            const Eigen::VectorXd ax = a * x;
            z = (ax + w).cwiseMax(l).cwiseMin(u);
            w += ax - z;
        }
        return x;
    }
}  // namespace

TEST(TrajectorySmoother, ZigZagInFreeSpaceGetsSmoother)
{
    const Trajectory original = zigZag();
    const JointLimits limits = limits2d(0.8);
    TrajectorySmootherOptions options;
    options.tubeRadius = 0.2;
    const TrajectorySmoother smoother(limits, alwaysValid, {}, options);
    const SmoothingResult r = smoother.smooth(original);

    ASSERT_TRUE(r.smoothed);
    EXPECT_EQ(r.status, SmoothingStatus::Smoothed);
    EXPECT_EQ(r.gridIntervals, 80u);  // 8 s / 0.1 s
    ASSERT_EQ(r.trajectory.times.size(), 81u);
    // The reported costs are the ones of the two trajectories on the same grid.
    EXPECT_NEAR(r.costBefore, accelerationCost(original, r.gridIntervals), 1e-9 * r.costBefore);
    EXPECT_NEAR(r.costAfter, accelerationCost(r.trajectory, r.gridIntervals), 1e-9 * r.costBefore);
    EXPECT_LT(r.costAfter, 0.25 * r.costBefore) << r.costBefore << " -> " << r.costAfter;
    expectSameEndpoints(r.trajectory, original);
    expectWithinLimits(r.trajectory, limits);
    // Inside the tube around the original at the same time.
    for (std::size_t k = 0; k < r.trajectory.times.size(); ++k)
    {
        const Eigen::VectorXd d = r.trajectory.positions[k] - at(original, r.trajectory.times[k]);
        EXPECT_LE(d.cwiseAbs().maxCoeff(), options.tubeRadius + 1e-12) << "point " << k;
    }
    EXPECT_EQ(r.attempts, 1);
    EXPECT_EQ(r.validationFailures, 0);
    EXPECT_GT(r.stateChecks, 0);
    EXPECT_GT(r.objectiveEvaluations, 0);
    EXPECT_LE(r.objectiveEvaluations, options.maxEvaluations);
    EXPECT_EQ(r.tubeRadius, options.tubeRadius);
}

TEST(TrajectorySmoother, TightVelocityLimitsAndWaitsAreKept)
{
    // Moves at exactly the velocity limit, waits 3 s, moves on: the smoother may only slow down.
    const Trajectory original =
        makeTrajectory({0.0, 2.0, 5.0, 7.0, 9.0}, {vec(0, 0), vec(1, 0), vec(1, 0), vec(1, 1), vec(0, 1)});
    JointLimits limits;
    limits.lower = vec(-1.0, -1.0);
    limits.upper = vec(1.0, 1.0);  // the path touches the upper bounds
    limits.maxVelocity = vec(0.5, 0.5);
    const TrajectorySmoother smoother(limits, alwaysValid);
    const SmoothingResult r = smoother.smooth(original);
    ASSERT_TRUE(r.smoothed) << static_cast<int>(r.status);
    EXPECT_LT(r.costAfter, 0.5 * r.costBefore);
    expectSameEndpoints(r.trajectory, original);
    expectWithinLimits(r.trajectory, limits);
}

TEST(TrajectorySmoother, ContinuousJointsArePlainReals)
{
    // Unbounded joint beyond 2 pi: no wrapping, values are smoothed as they are.
    const Trajectory original = makeTrajectory({0.0, 1.0, 2.0}, {vec(6.0, 0.0), vec(7.0, 0.5), vec(6.5, 1.0)});
    JointLimits limits;
    limits.maxVelocity = vec(2.0, 2.0);
    const TrajectorySmoother smoother(limits, alwaysValid);
    const SmoothingResult r = smoother.smooth(original);
    ASSERT_TRUE(r.smoothed);
    EXPECT_LT(r.costAfter, r.costBefore);
    expectSameEndpoints(r.trajectory, original);
    for (const Eigen::VectorXd &q : r.trajectory.positions)
    {
        EXPECT_GT(q[0], 5.9);  // stays near the unwrapped values, not wrapped to [-pi, pi)
    }
}

TEST(TrajectorySmoother, ObstacleSkirtedByThePathStaysValid)
{
    const Trajectory original = aroundDisc();
    ASSERT_LT(firstInvalidTime(original, outsideDisc, 1e-3), 0.0);  // the original is valid
    const JointLimits limits = limits2d(1.0);
    TrajectorySmootherOptions options;
    options.tubeRadius = 0.2;
    options.maxAttempts = 6;
    options.validationResolution = 0.01;

    // Without the check the smoothed corner would cut into the disc: the check matters here.
    const SmoothingResult blind = TrajectorySmoother(limits, alwaysValid, {}, options).smooth(original);
    ASSERT_TRUE(blind.smoothed);
    EXPECT_GE(firstInvalidTime(blind.trajectory, outsideDisc, 1e-3), 0.0);

    const SmoothingResult r = TrajectorySmoother(limits, outsideDisc, {}, options).smooth(original);
    ASSERT_TRUE(r.smoothed) << static_cast<int>(r.status);
    EXPECT_GE(r.validationFailures, 1);
    EXPECT_EQ(r.attempts, r.validationFailures + 1);
    EXPECT_LT(r.tubeRadius, options.tubeRadius);
    EXPECT_LT(r.costAfter, r.costBefore);
    expectSameEndpoints(r.trajectory, original);
    expectWithinLimits(r.trajectory, limits);
    EXPECT_LT(firstInvalidTime(r.trajectory, outsideDisc, 1e-3), 0.0);
}

TEST(TrajectorySmoother, ClearanceKeepsThePathAwayFromTheObstacle)
{
    const Trajectory original = aroundDisc();
    const JointLimits limits = limits2d(1.0);
    TrajectorySmootherOptions options;
    options.tubeRadius = 0.2;
    options.validationResolution = 0.01;
    const ClearanceFn clearance = [](const Eigen::VectorXd &q, double /*t*/, Eigen::VectorXd &gradient) {
        const Eigen::Vector2d d = Eigen::Vector2d(q[0], q[1]) - kDiscCentre;
        const double norm = d.norm();
        gradient = d / norm;
        return norm - kDiscRadius;
    };
    const SmoothingResult r = TrajectorySmoother(limits, outsideDisc, clearance, options).smooth(original);
    ASSERT_TRUE(r.smoothed) << static_cast<int>(r.status);
    // The clearance term keeps the first, widest tube valid.
    EXPECT_EQ(r.validationFailures, 0);
    EXPECT_EQ(r.tubeRadius, options.tubeRadius);
    EXPECT_GT(r.clearanceEvaluations, 0);
    EXPECT_LT(r.costAfter, 0.5 * r.costBefore);
    expectSameEndpoints(r.trajectory, original);
    expectWithinLimits(r.trajectory, limits);
    EXPECT_LT(firstInvalidTime(r.trajectory, outsideDisc, 1e-3), 0.0);
}

TEST(TrajectorySmoother, OnlyTheOriginalIsValidSoItIsReturnedUnchanged)
{
    const Trajectory original = zigZag();
    // Pathological: valid only exactly on the original trajectory.
    const StateValidityFn onOriginal = [original](const Eigen::VectorXd &q, double t) {
        return (q - at(original, t)).cwiseAbs().maxCoeff() <= 1e-12;
    };
    TrajectorySmootherOptions options;
    options.maxAttempts = 3;
    const SmoothingResult r = TrajectorySmoother(limits2d(0.8), onOriginal, {}, options).smooth(original);
    EXPECT_FALSE(r.smoothed);
    EXPECT_EQ(r.status, SmoothingStatus::ValidationFailed);
    EXPECT_EQ(r.attempts, 3);
    EXPECT_EQ(r.validationFailures, 3);
    EXPECT_EQ(r.costAfter, r.costBefore);
    EXPECT_EQ(r.tubeRadius, 0.0);
    expectIdentical(r.trajectory, original);
}

TEST(TrajectorySmoother, Deterministic)
{
    const Trajectory original = aroundDisc();
    TrajectorySmootherOptions options;
    options.tubeRadius = 0.2;
    const TrajectorySmoother smoother(limits2d(1.0), outsideDisc, {}, options);
    const SmoothingResult a = smoother.smooth(original);
    const SmoothingResult b = smoother.smooth(original);
    ASSERT_TRUE(a.smoothed);
    expectIdentical(a.trajectory, b.trajectory);
    EXPECT_EQ(a.costAfter, b.costAfter);
    EXPECT_EQ(a.objectiveEvaluations, b.objectiveEvaluations);
    EXPECT_EQ(a.stateChecks, b.stateChecks);
    EXPECT_EQ(a.validationFailures, b.validationFailures);
}

TEST(TrajectorySmoother, NothingToSmoothIsReturnedUnchanged)
{
    int calls = 0;
    const StateValidityFn counting = [&calls](const Eigen::VectorXd &, double) {
        ++calls;
        return true;
    };
    const TrajectorySmoother smoother(limits2d(1.0), counting);

    const Trajectory empty;
    EXPECT_EQ(smoother.smooth(empty).status, SmoothingStatus::TooFewPoints);
    const Trajectory single = makeTrajectory({1.0}, {vec(0.5, 0.5)});
    const Trajectory pair = makeTrajectory({1.0, 2.0}, {vec(0.5, 0.5), vec(1.0, 0.0)});
    const Trajectory instant = makeTrajectory({1.0, 1.0, 1.0}, {vec(0.5, 0.5), vec(0.5, 0.5), vec(0.5, 0.5)});
    const Trajectory straight = makeTrajectory({0.0, 1.0, 2.0}, {vec(0, 0), vec(0.5, 0.5), vec(1.0, 1.0)});
    const Trajectory outside = makeTrajectory({0.0, 1.0, 2.0}, {vec(0, 0), vec(0.5, 1.5), vec(1.0, 0)});
    const std::pair<const Trajectory *, SmoothingStatus> cases[] = {{&single, SmoothingStatus::TooFewPoints},
                                                                    {&pair, SmoothingStatus::TooFewPoints},
                                                                    {&instant, SmoothingStatus::ZeroDuration},
                                                                    {&straight, SmoothingStatus::NoImprovement},
                                                                    {&outside, SmoothingStatus::OutOfBounds}};
    for (const auto &[trajectory, status] : cases)
    {
        const SmoothingResult r = smoother.smooth(*trajectory);
        EXPECT_FALSE(r.smoothed);
        EXPECT_EQ(r.status, status);
        EXPECT_EQ(r.costAfter, r.costBefore);
        expectIdentical(r.trajectory, *trajectory);
    }
    EXPECT_EQ(calls, 0);
}

TEST(TrajectorySmoother, RejectsMalformedInput)
{
    EXPECT_THROW(TrajectorySmoother(limits2d(1.0), StateValidityFn{}), std::invalid_argument);
    JointLimits bad = limits2d(1.0);
    bad.maxVelocity = Eigen::VectorXd::Zero(2);
    EXPECT_THROW(TrajectorySmoother(bad, alwaysValid), std::invalid_argument);
    bad = limits2d(1.0);
    bad.upper = Eigen::VectorXd::Constant(3, 1.0);
    EXPECT_THROW(TrajectorySmoother(bad, alwaysValid), std::invalid_argument);
    TrajectorySmootherOptions options;
    options.tubeShrink = 1.0;
    EXPECT_THROW(TrajectorySmoother(limits2d(1.0), alwaysValid, {}, options), std::invalid_argument);
    options = {};
    options.shrinkWindow = -1.0;
    EXPECT_THROW(TrajectorySmoother(limits2d(1.0), alwaysValid, {}, options), std::invalid_argument);

    const TrajectorySmoother smoother(limits2d(1.0), alwaysValid);
    Trajectory sizes = zigZag();
    sizes.times.pop_back();
    EXPECT_THROW(smoother.smooth(sizes), std::invalid_argument);
    Trajectory decreasing = zigZag();
    decreasing.times[2] = decreasing.times[1];
    EXPECT_THROW(smoother.smooth(decreasing), std::invalid_argument);
    Trajectory dimension = zigZag();
    dimension.positions[2] = Eigen::VectorXd::Zero(3);
    EXPECT_THROW(smoother.smooth(dimension), std::invalid_argument);
}

TEST(TrajectorySmoother, BandedQpIsTheExactOptimumOfADenseReference)
{
    // Two joints, knots on the 0.1 s grid (N = 12): a tight tube and velocity limits that both
    // bind at the optimum, and a position bound that the original touches (it clips the tube).
    const Trajectory original = makeTrajectory(
        {0.0, 0.3, 0.6, 0.9, 1.2}, {vec(0.0, 0.0), vec(0.15, 0.3), vec(0.0, 0.6), vec(0.2, 0.3), vec(0.1, 0.3)});
    JointLimits limits;
    limits.lower = vec(-1.0, -1.0);
    limits.upper = vec(1.0, 0.6);  // the corner at 0.6 touches it
    limits.maxVelocity = vec(0.8, 1.05);
    TrajectorySmootherOptions options;
    options.tubeRadius = 0.03;
    const SmoothingResult r = TrajectorySmoother(limits, alwaysValid, {}, options).smooth(original);
    ASSERT_TRUE(r.smoothed) << static_cast<int>(r.status);
    ASSERT_EQ(r.gridIntervals, 12u);
    const double h = 0.1;
    const Eigen::Index m = 11;
    bool boxActive = false;
    bool stepActive = false;
    for (Eigen::Index j = 0; j < 2; ++j)
    {
        Eigen::VectorXd lo(m), hi(m);
        for (Eigen::Index k = 0; k < m; ++k)
        {
            const double x0 = at(original, h * static_cast<double>(k + 1))[j];
            lo[k] = std::max(limits.lower[j], x0 - options.tubeRadius);
            hi[k] = std::min(limits.upper[j], x0 + options.tubeRadius);
        }
        const double step = (1.0 - options.velocityMargin) * limits.maxVelocity[j] * h;
        const Eigen::VectorXd ref =
            denseReference(original.positions.front()[j], original.positions.back()[j], lo, hi, step);
        for (Eigen::Index k = 0; k < m; ++k)
        {
            const double x = r.trajectory.positions[static_cast<std::size_t>(k + 1)][j];
            EXPECT_NEAR(x, ref[k], 1e-6) << "joint " << j << " point " << k + 1;
            boxActive = boxActive || std::min(ref[k] - lo[k], hi[k] - ref[k]) < 1e-7;
            const double previous = k == 0 ? original.positions.front()[j] : ref[k - 1];
            stepActive = stepActive || std::abs(ref[k] - previous) > step - 1e-7;
        }
    }
    EXPECT_TRUE(boxActive);
    EXPECT_TRUE(stepActive);
    expectWithinLimits(r.trajectory, limits);
}

TEST(TrajectorySmoother, BandedQpIsNoWorseThanLbfgsAndConvergesInFewIterations)
{
    // 10 joints, 12 corners, ~20 s: the planner's kind of input. The QP is the exact optimum of
    // the problem L-BFGS approximates with penalties, so it may not be (noticeably) worse.
    const std::size_t dof = 10;
    for (unsigned seed = 1; seed <= 3; ++seed)
    {
        const Trajectory original = randomCorners(dof, 12, 1.0, seed);
        TrajectorySmootherOptions options;
        options.maxEvaluations = 400;
        const SmoothingResult qp = TrajectorySmoother(wideLimits(dof, 1.0), alwaysValid, {}, options).smooth(original);
        options.method = SmoothingMethod::Lbfgs;
        const SmoothingResult lbfgs =
            TrajectorySmoother(wideLimits(dof, 1.0), alwaysValid, {}, options).smooth(original);
        ASSERT_TRUE(qp.smoothed) << "seed " << seed;
        ASSERT_TRUE(lbfgs.smoothed) << "seed " << seed;
        EXPECT_EQ(qp.costBefore, lbfgs.costBefore);
        EXPECT_LE(qp.costAfter, lbfgs.costAfter * (1.0 + 1e-6)) << "seed " << seed;
        // Interior-point iterations summed over the joints: a handful each.
        EXPECT_GT(qp.objectiveEvaluations, 0);
        EXPECT_LE(qp.objectiveEvaluations, 40 * static_cast<int>(dof)) << "seed " << seed;
        expectWithinLimits(qp.trajectory, wideLimits(dof, 1.0));
        expectSameEndpoints(qp.trajectory, original);
        for (std::size_t k = 0; k < qp.trajectory.times.size(); ++k)
        {
            const Eigen::VectorXd d = qp.trajectory.positions[k] - at(original, qp.trajectory.times[k]);
            EXPECT_LE(d.cwiseAbs().maxCoeff(), options.tubeRadius) << "point " << k;
        }
    }
}

TEST(TrajectorySmoother, BandedQpOnTheLongestGridKeepsTheLimitsAndIsDeterministic)
{
    // 2000 intervals (the cap), limits binding: the banded solves stay accurate at the
    // conditioning of the longest grids (~N^4).
    const std::size_t dof = 3;
    const Trajectory original = randomCorners(dof, 140, 0.5, 7);
    ASSERT_GT(original.times.back(), 200.0);
    JointLimits limits = wideLimits(dof, 0.5);
    const SmoothingResult a = TrajectorySmoother(limits, alwaysValid).smooth(original);
    const SmoothingResult b = TrajectorySmoother(limits, alwaysValid).smooth(original);
    ASSERT_TRUE(a.smoothed);
    EXPECT_EQ(a.gridIntervals, 2000u);
    EXPECT_LT(a.costAfter, 0.2 * a.costBefore);
    expectWithinLimits(a.trajectory, limits);
    expectIdentical(a.trajectory, b.trajectory);
    EXPECT_EQ(a.objectiveEvaluations, b.objectiveEvaluations);
    // Some step at the limit (tightened by the margin): the velocity limits are really active.
    double fastest = 0.0;
    for (std::size_t k = 1; k < a.trajectory.times.size(); ++k)
    {
        const double dt = a.trajectory.times[k] - a.trajectory.times[k - 1];
        fastest =
            std::max(fastest, (a.trajectory.positions[k] - a.trajectory.positions[k - 1]).cwiseAbs().maxCoeff() / dt);
    }
    EXPECT_GT(fastest, 0.5 * (1.0 - 2e-3));
    EXPECT_LE(fastest, 0.5);
}

TEST(TrajectorySmoother, TheTubeShrinksOnlyNearTheRejectedSamples)
{
    // Around the first corner (t = 2 s) only configurations within 0.01 of the original are
    // valid; the corners at 4 s and 6 s are free. After the first attempt fails, the tube shrinks
    // near t = 2 s only, so those corners keep their full smoothing: far lower cost than when the
    // whole tube shrinks (shrinkWindow = inf).
    const Trajectory original = zigZag();
    const StateValidityFn nearFirstCorner = [original](const Eigen::VectorXd &q, double t) {
        return std::abs(t - 2.0) > 0.6 || (q - at(original, t)).cwiseAbs().maxCoeff() <= 0.01;
    };
    TrajectorySmootherOptions options;
    options.maxAttempts = 2;
    options.tubeShrink = 0.05;
    const SmoothingResult local = TrajectorySmoother(limits2d(0.8), nearFirstCorner, {}, options).smooth(original);
    options.shrinkWindow = std::numeric_limits<double>::infinity();
    const SmoothingResult global = TrajectorySmoother(limits2d(0.8), nearFirstCorner, {}, options).smooth(original);
    for (const SmoothingResult *r : {&local, &global})
    {
        ASSERT_TRUE(r->smoothed) << static_cast<int>(r->status);
        EXPECT_EQ(r->attempts, 2);
        EXPECT_EQ(r->validationFailures, 1);
        EXPECT_NEAR(r->tubeRadius, options.tubeRadius * options.tubeShrink, 1e-15);
        EXPECT_LT(firstInvalidTime(r->trajectory, nearFirstCorner, 1e-3), 0.0);
    }
    EXPECT_LT(local.costAfter, 0.7 * global.costAfter) << local.costAfter << " vs " << global.costAfter;
    // The corner at 4 s is cut down to the full tube's boundary only with the local shrink.
    EXPECT_GT((at(local.trajectory, 4.0) - at(original, 4.0)).cwiseAbs().maxCoeff(), 0.9 * options.tubeRadius);
    EXPECT_LT((at(global.trajectory, 4.0) - at(original, 4.0)).cwiseAbs().maxCoeff(), 0.1 * options.tubeRadius);
}
