// SPDX-License-Identifier: BSD-3-Clause
// Trajectory smoothing of paper Sec. IV-C: squared accelerations on a uniform grid minimised
// inside a tube around the original under velocity limits with a safety margin, and the caller's
// state check as the final judge. Without a clearance term the problem is one convex quadratic
// program per joint with a pentadiagonal Hessian, solved exactly by an interior-point method with
// banded Newton systems; with one, NLopt's L-BFGS with penalties.
#include <stamp/tamp/TrajectorySmoother.h>

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace stamp::tamp
{
    namespace
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();

        /** Uniform grid times t0 + k h (k = 0..N), the last exactly the end time. */
        std::vector<double> gridTimes(double start, double end, std::size_t intervals)
        {
            std::vector<double> times(intervals + 1);
            const double h = (end - start) / static_cast<double>(intervals);
            for (std::size_t k = 0; k < intervals; ++k)
            {
                times[k] = start + static_cast<double>(k) * h;
            }
            times[intervals] = end;
            return times;
        }

        /** Integral of |q''|^2 from second differences of grid points spaced h apart. */
        double gridCost(const std::vector<Eigen::VectorXd> &q, double h)
        {
            double sum = 0.0;
            for (std::size_t k = 1; k + 1 < q.size(); ++k)
            {
                sum += (q[k + 1] - 2.0 * q[k] + q[k - 1]).squaredNorm();
            }
            return sum / (h * h * h);
        }

        /** The optimization problem of one attempt; x holds the interior grid points
            q_1 .. q_{N-1}, dof values each. */
        struct Problem
        {
            std::size_t dof{0};
            std::size_t intervals{0};
            std::vector<double> times;  // grid times, N + 1
            Eigen::VectorXd first;      // q_0 (fixed)
            Eigen::VectorXd last;       // q_N (fixed)
            Eigen::VectorXd stepLimit;  // (1 - margin) * vmax_j * h, per joint (inf: none)
            const ClearanceFn *clearance{nullptr};
            std::vector<double> clearanceTarget;  // per interior point
            double weight{1.0};                   // penalty weight mu of the current stage
            int evaluations{0};
            int clearanceEvaluations{0};
            int budget{0};  // evaluations allowed in the current stage
            double bestValue{kInf};
            std::vector<double> best;  // lowest objective seen in the current stage
            std::exception_ptr error;
            nlopt_opt opt{nullptr};
            Eigen::VectorXd q;  // scratch for the clearance call
            Eigen::VectorXd clearanceGradient;

            double point(const double *x, std::size_t k, std::size_t j) const
            {
                if (k == 0)
                {
                    return first[static_cast<Eigen::Index>(j)];
                }
                if (k == intervals)
                {
                    return last[static_cast<Eigen::Index>(j)];
                }
                return x[(k - 1) * dof + j];
            }

            /** Adds g to the gradient entry of grid point k, joint j (if k is interior). */
            void accumulate(double *grad, std::size_t k, std::size_t j, double g) const
            {
                if (grad != nullptr && k > 0 && k < intervals)
                {
                    grad[(k - 1) * dof + j] += g;
                }
            }

            double evaluate(const double *x, double *grad)
            {
                const std::size_t n = (intervals - 1) * dof;
                if (grad != nullptr)
                {
                    std::fill(grad, grad + n, 0.0);
                }
                double f = 0.0;
                for (std::size_t j = 0; j < dof; ++j)
                {
                    // Squared second differences (the acceleration cost up to the constant h^-3).
                    for (std::size_t k = 1; k < intervals; ++k)
                    {
                        const double a = point(x, k + 1, j) - 2.0 * point(x, k, j) + point(x, k - 1, j);
                        f += a * a;
                        accumulate(grad, k - 1, j, 2.0 * a);
                        accumulate(grad, k, j, -4.0 * a);
                        accumulate(grad, k + 1, j, 2.0 * a);
                    }
                    // Velocity limits: quadratic penalty on the excess over the tightened step.
                    const double limit = stepLimit[static_cast<Eigen::Index>(j)];
                    if (std::isfinite(limit))
                    {
                        for (std::size_t k = 0; k < intervals; ++k)
                        {
                            const double d = point(x, k + 1, j) - point(x, k, j);
                            const double excess = std::abs(d) - limit;
                            if (excess > 0.0)
                            {
                                f += weight * excess * excess;
                                const double g = 2.0 * weight * excess * (d > 0.0 ? 1.0 : -1.0);
                                accumulate(grad, k + 1, j, g);
                                accumulate(grad, k, j, -g);
                            }
                        }
                    }
                }
                // Clearance: do not come closer than the target (a soft term; validation decides).
                if (clearance != nullptr)
                {
                    for (std::size_t k = 1; k < intervals; ++k)
                    {
                        for (std::size_t j = 0; j < dof; ++j)
                        {
                            q[static_cast<Eigen::Index>(j)] = x[(k - 1) * dof + j];
                        }
                        const double c = (*clearance)(q, times[k], clearanceGradient);
                        ++clearanceEvaluations;
                        const double shortfall = clearanceTarget[k - 1] - c;
                        if (shortfall > 0.0)
                        {
                            f += weight * shortfall * shortfall;
                            if (grad != nullptr)
                            {
                                if (clearanceGradient.size() != q.size())
                                {
                                    throw std::runtime_error("TrajectorySmoother: clearance gradient of wrong size");
                                }
                                for (std::size_t j = 0; j < dof; ++j)
                                {
                                    grad[(k - 1) * dof + j] -=
                                        2.0 * weight * shortfall * clearanceGradient[static_cast<Eigen::Index>(j)];
                                }
                            }
                        }
                    }
                }
                return f;
            }

            static double objective(unsigned n, const double *x, double *grad, void *data)
            {
                auto *problem = static_cast<Problem *>(data);
                ++problem->evaluations;
                --problem->budget;
                double f = kInf;
                try
                {
                    f = problem->evaluate(x, grad);
                }
                catch (...)
                {
                    // Exceptions must not unwind through NLopt's C code: stop and rethrow later.
                    problem->error = std::current_exception();
                    nlopt_force_stop(problem->opt);
                    return kInf;
                }
                if (std::isfinite(f) && f < problem->bestValue)
                {
                    problem->bestValue = f;
                    problem->best.assign(x, x + n);
                }
                return f;
            }
        };

        /** Symmetric pentadiagonal matrix: main diagonal d0, first and second off-diagonals d1,
            d2. factor() overwrites it with its LDL^T factors (unit L with sub-diagonals d1, d2,
            D in d0); solve() then solves with them in place. */
        struct Pentadiagonal
        {
            std::vector<double> d0, d1, d2;

            void resize(std::size_t m)
            {
                d0.assign(m, 0.0);
                d1.assign(m, 0.0);
                d2.assign(m, 0.0);
            }

            /** y = A x (before factor()). */
            void multiply(const std::vector<double> &x, std::vector<double> &y) const
            {
                const std::size_t m = d0.size();
                for (std::size_t i = 0; i < m; ++i)
                {
                    double v = d0[i] * x[i];
                    if (i + 1 < m)
                    {
                        v += d1[i] * x[i + 1];
                    }
                    if (i + 2 < m)
                    {
                        v += d2[i] * x[i + 2];
                    }
                    if (i >= 1)
                    {
                        v += d1[i - 1] * x[i - 1];
                    }
                    if (i >= 2)
                    {
                        v += d2[i - 2] * x[i - 2];
                    }
                    y[i] = v;
                }
            }

            /** Banded LDL^T (no pivoting: the matrix is symmetric positive definite); false if a
                pivot is not positive (lost to rounding). */
            bool factor()
            {
                const std::size_t m = d0.size();
                for (std::size_t i = 0; i < m; ++i)
                {
                    double d = d0[i];
                    if (i >= 1)
                    {
                        d -= d1[i - 1] * d1[i - 1] * d0[i - 1];
                    }
                    if (i >= 2)
                    {
                        d -= d2[i - 2] * d2[i - 2] * d0[i - 2];
                    }
                    if (!(d > 0.0))
                    {
                        return false;
                    }
                    d0[i] = d;
                    if (i + 1 < m)
                    {
                        double a = d1[i];
                        if (i >= 1)
                        {
                            a -= d2[i - 1] * d1[i - 1] * d0[i - 1];
                        }
                        d1[i] = a / d;
                    }
                    if (i + 2 < m)
                    {
                        d2[i] /= d;
                    }
                }
                return true;
            }

            void solve(std::vector<double> &x) const
            {
                const std::size_t m = d0.size();
                for (std::size_t i = 1; i < m; ++i)
                {
                    x[i] -= d1[i - 1] * x[i - 1] + (i >= 2 ? d2[i - 2] * x[i - 2] : 0.0);
                }
                for (std::size_t i = 0; i < m; ++i)
                {
                    x[i] /= d0[i];
                }
                for (std::size_t i = m - 1; i-- > 0;)
                {
                    x[i] -= d1[i] * x[i + 1] + (i + 2 < m ? d2[i] * x[i + 2] : 0.0);
                }
            }
        };

        /** One joint's smoothing program (SmoothingMethod::BandedQp) over the interior grid values
            x_1 .. x_{N-1} (stored 0-based) with x_0 = first and x_N = last fixed:
              minimize 1/2 sum_{k=1}^{N-1} (x_{k+1} - 2 x_k + x_{k-1})^2
              subject to lower_k <= x_k <= upper_k and |x_k - x_{k-1}| <= step (k = 1 .. N).
            The cost is the grid's acceleration cost up to the factor 2 / h^3; step = inf drops
            the velocity rows. */
        struct JointProgram
        {
            double first{0.0};
            double last{0.0};
            std::vector<double> lower, upper;
            double step{kInf};
        };

        /** Row r of the constraints G x <= rhs: coefficient c0 on variable i0 and, when i1 >= 0,
            c1 on variable i1 = i0 + 1; fixed end values are folded into rhs. */
        struct ConstraintRows
        {
            std::vector<int> i0, i1;
            std::vector<double> c0, c1, rhs;

            void add(int a, double ca, int b, double cb, double h)
            {
                // Keep the first variable in i0 (and i1 = i0 + 1 when both are present).
                if (a < 0)
                {
                    std::swap(a, b);
                    std::swap(ca, cb);
                }
                i0.push_back(a);
                c0.push_back(ca);
                i1.push_back(b);
                c1.push_back(cb);
                rhs.push_back(h);
            }
            std::size_t size() const { return rhs.size(); }

            double row(std::size_t r, const std::vector<double> &x) const
            {
                return c0[r] * x[static_cast<std::size_t>(i0[r])] +
                       (i1[r] >= 0 ? c1[r] * x[static_cast<std::size_t>(i1[r])] : 0.0);
            }
            /** g += G^T t. */
            void addTransposed(const std::vector<double> &t, std::vector<double> &g) const
            {
                for (std::size_t r = 0; r < size(); ++r)
                {
                    g[static_cast<std::size_t>(i0[r])] += c0[r] * t[r];
                    if (i1[r] >= 0)
                    {
                        g[static_cast<std::size_t>(i1[r])] += c1[r] * t[r];
                    }
                }
            }
        };

        /** The rows of JointProgram's box and first-difference constraints. */
        ConstraintRows constraintRows(const JointProgram &program)
        {
            const std::size_t m = program.lower.size();
            const int mi = static_cast<int>(m);
            ConstraintRows rows;
            for (int i = 0; i < mi; ++i)
            {
                rows.add(i, 1.0, -1, 0.0, program.upper[static_cast<std::size_t>(i)]);
                rows.add(i, -1.0, -1, 0.0, -program.lower[static_cast<std::size_t>(i)]);
            }
            if (std::isfinite(program.step))
            {
                // d_k = x_k - x_{k-1}, k = 1 .. N; x_k is variable k - 1 (k < N), x_{k-1} variable k - 2.
                for (int k = 1; k <= mi + 1; ++k)
                {
                    const int newer = k <= mi ? k - 1 : -1;
                    const int older = k >= 2 ? k - 2 : -1;
                    const double fixed = (newer < 0 ? program.last : 0.0) - (older < 0 ? program.first : 0.0);
                    rows.add(older, -1.0, newer, 1.0, program.step - fixed);
                    rows.add(older, 1.0, newer, -1.0, program.step + fixed);
                }
            }
            return rows;
        }

        /** Hessian H and linear term c of the program's objective 1/2 x^T H x + c^T x + const. */
        void objectiveTerms(const JointProgram &program, Pentadiagonal &hessian, std::vector<double> &linear)
        {
            const std::size_t m = program.lower.size();
            hessian.resize(m);
            linear.assign(m, 0.0);
            const long mi = static_cast<long>(m);
            for (long k = 1; k <= mi; ++k)
            {
                // Row x_{k+1} - 2 x_k + x_{k-1}: variables k (x_{k+1}), k - 1 (x_k), k - 2 (x_{k-1}).
                long idx[3] = {k - 2, k - 1, k};
                const double coef[3] = {1.0, -2.0, 1.0};
                double constant = 0.0;
                if (idx[0] < 0)
                {
                    constant += program.first;
                    idx[0] = -1;
                }
                if (idx[2] >= mi)
                {
                    constant += program.last;
                    idx[2] = -1;
                }
                for (int a = 0; a < 3; ++a)
                {
                    if (idx[a] < 0)
                    {
                        continue;
                    }
                    const auto p = static_cast<std::size_t>(idx[a]);
                    linear[p] += coef[a] * constant;
                    hessian.d0[p] += coef[a] * coef[a];
                    for (int b = a + 1; b < 3; ++b)
                    {
                        if (idx[b] >= 0)
                        {
                            (b - a == 1 ? hessian.d1 : hessian.d2)[p] += coef[a] * coef[b];
                        }
                    }
                }
            }
        }

        /** Backward reachable intervals [lo_k, hi_k] of the program: the values of x_k from which
            the fixed end can be reached within the box and the step; false if the program has no
            feasible point (an interval empty or the start too far). */
        bool reachableIntervals(const JointProgram &program, std::vector<double> &lo, std::vector<double> &hi)
        {
            const std::size_t m = program.lower.size();
            lo.resize(m);
            hi.resize(m);
            double nextLo = program.last;
            double nextHi = program.last;
            for (std::size_t i = m; i-- > 0;)
            {
                lo[i] = std::max(program.lower[i], nextLo - program.step);
                hi[i] = std::min(program.upper[i], nextHi + program.step);
                if (!(lo[i] <= hi[i]))
                {
                    return false;
                }
                nextLo = lo[i];
                nextHi = hi[i];
            }
            return program.first >= nextLo - program.step && program.first <= nextHi + program.step;
        }

        /** Moves x (nearly feasible, from the interior-point method) onto the feasible set
            exactly: forward, each x_k is clamped into the step around x_{k-1} intersected with
            the backward reachable interval, which is never empty because x_{k-1} is in its own. */
        void makeFeasible(const JointProgram &program, const std::vector<double> &lo, const std::vector<double> &hi,
                          std::vector<double> &x)
        {
            double previous = program.first;
            for (std::size_t i = 0; i < x.size(); ++i)
            {
                const double a = std::max(lo[i], previous - program.step);
                const double b = std::min(hi[i], previous + program.step);
                x[i] = a <= b ? std::clamp(x[i], a, b) : 0.5 * (a + b);  // a > b: rounding only
                previous = x[i];
            }
        }

        /** The original's objective 1/2 sum of squared second differences of JointProgram. */
        double jointObjective(const JointProgram &program, const std::vector<double> &x)
        {
            const std::size_t m = x.size();
            double objective = 0.0;
            double prev2 = program.first;
            double prev1 = m > 0 ? x[0] : program.last;
            for (std::size_t k = 1; k <= m; ++k)
            {
                const double next = k < m ? x[k] : program.last;
                const double a = next - 2.0 * prev1 + prev2;
                objective += 0.5 * a * a;
                prev2 = prev1;
                prev1 = next;
            }
            return objective;
        }

        /** Primal-dual interior-point method with Mehrotra's predictor-corrector for one
            JointProgram (Nocedal & Wright, Numerical Optimization, 2nd ed., Alg. 16.4 for QPs):
            minimize 1/2 x^T H x + c^T x subject to G x + s = rhs, s >= 0, with duals z >= 0. The
            Newton system reduces to (H + G^T Z S^-1 G) dx = r, pentadiagonal because every
            constraint row couples at most two neighbouring variables: O(N) per iteration. */
        class InteriorPoint
        {
        public:
            InteriorPoint(const JointProgram &program, std::vector<double> &x)
              : rows_(constraintRows(program)), x_(x), m_(x.size()), p_(rows_.size())
            {
                objectiveTerms(program, hessian_, linear_);
                for (std::vector<double> *v : {&rd_, &dx_, &dxa_})
                {
                    v->resize(m_);
                }
                for (std::vector<double> *v : {&s_, &z_, &rp_, &rc_, &t_, &ds_, &dz_, &dsa_, &dza_})
                {
                    v->resize(p_);
                }
            }

            /** Runs from x (the original) until the residuals and the duality gap are small
                relative to the original's objective and gradient, or maxIterations. Returns the
                iterations run; x is then the last finite iterate, which may be outside the
                constraints by rounding (see makeFeasible()). */
            int solve(const JointProgram &program, int maxIterations)
            {
                const double objective0 = jointObjective(program, x_);
                residuals();
                double gradient0 = 0.0;  // |H x0 + c|, the duals being zero here
                for (std::size_t i = 0; i < m_; ++i)
                {
                    gradient0 = std::max(gradient0, std::abs(rd_[i]));
                }
                if (!(objective0 > 0.0) || !(gradient0 > 0.0))
                {
                    return 0;  // already straight: the unconstrained and so the constrained optimum
                }
                double rhsScale = 1.0;
                for (std::size_t r = 0; r < p_; ++r)
                {
                    rhsScale = std::max(rhsScale, std::abs(rows_.rhs[r]));
                }
                const double primalTol = 1e-10 * rhsScale;
                const double dualTol = 1e-9 * gradient0;
                const double gapTol = 1e-9 * objective0;
                start(program, objective0);

                std::vector<double> lastGood = x_;
                int iterations = 0;
                while (iterations < maxIterations)
                {
                    const Residual res = residuals();
                    if (res.dual <= dualTol && res.primal <= primalTol && res.gap <= gapTol)
                    {
                        break;
                    }
                    if (!std::isfinite(res.dual + res.primal + res.gap) || !(res.gap > 0.0))
                    {
                        // Lost to rounding (a feasible set without interior, e.g. a joint at its
                        // speed limit all the way): keep the last finite iterate.
                        x_ = lastGood;
                        break;
                    }
                    lastGood = x_;
                    ++iterations;
                    if (!step(res.gap))
                    {
                        break;
                    }
                }
                return iterations;
            }

        private:
            struct Residual
            {
                double dual{0.0}, primal{0.0}, gap{0.0};  // max |rd|, max |rp|, s^T z
            };

            /** Slacks from the original (floored: the original may touch a bound or move at the
                untightened limit), duals with s_i z_i equal, their sum the original's objective. */
            void start(const JointProgram &program, double objective0)
            {
                double slackFloor = kInf;
                for (std::size_t i = 0; i < m_; ++i)
                {
                    slackFloor = std::min(slackFloor, program.upper[i] - program.lower[i]);
                }
                slackFloor = 1e-2 * slackFloor;
                const double mu0 = objective0 / static_cast<double>(p_);
                for (std::size_t r = 0; r < p_; ++r)
                {
                    s_[r] = std::max(rows_.rhs[r] - rows_.row(r, x_), slackFloor);
                    z_[r] = mu0 / s_[r];
                }
            }

            /** rd = H x + c + G^T z, rp = G x + s - rhs and the gap s^T z. */
            Residual residuals()
            {
                hessian_.multiply(x_, rd_);
                for (std::size_t i = 0; i < m_; ++i)
                {
                    rd_[i] += linear_[i];
                }
                rows_.addTransposed(z_, rd_);
                Residual res;
                for (std::size_t i = 0; i < m_; ++i)
                {
                    res.dual = std::max(res.dual, std::abs(rd_[i]));
                }
                for (std::size_t r = 0; r < p_; ++r)
                {
                    rp_[r] = rows_.row(r, x_) + s_[r] - rows_.rhs[r];
                    res.primal = std::max(res.primal, std::abs(rp_[r]));
                    res.gap += s_[r] * z_[r];
                }
                return res;
            }

            /** One predictor-corrector step; false if the normal matrix or the step length is
                lost to rounding (x unchanged then). */
            bool step(double gap)
            {
                const double mu = gap / static_cast<double>(p_);
                // Normal matrix H + G^T (Z / S) G.
                normal_.d0 = hessian_.d0;
                normal_.d1 = hessian_.d1;
                normal_.d2 = hessian_.d2;
                for (std::size_t r = 0; r < p_; ++r)
                {
                    const double w = z_[r] / s_[r];
                    const auto a = static_cast<std::size_t>(rows_.i0[r]);
                    normal_.d0[a] += w * rows_.c0[r] * rows_.c0[r];
                    if (rows_.i1[r] >= 0)
                    {
                        normal_.d0[a + 1] += w * rows_.c1[r] * rows_.c1[r];
                        normal_.d1[a] += w * rows_.c0[r] * rows_.c1[r];
                    }
                }
                if (!normal_.factor())
                {
                    return false;
                }
                // Predictor (affine scaling), then the centred corrector (sigma = (mu_aff/mu)^3).
                for (std::size_t r = 0; r < p_; ++r)
                {
                    rc_[r] = s_[r] * z_[r];
                }
                direction(dxa_, dsa_, dza_);
                const double alphaAffine = maxStep(dsa_, dza_);
                double gapAffine = 0.0;
                for (std::size_t r = 0; r < p_; ++r)
                {
                    gapAffine += (s_[r] + alphaAffine * dsa_[r]) * (z_[r] + alphaAffine * dza_[r]);
                }
                const double ratio = gapAffine / gap;
                const double sigma = ratio * ratio * ratio;
                for (std::size_t r = 0; r < p_; ++r)
                {
                    rc_[r] = s_[r] * z_[r] + dsa_[r] * dza_[r] - sigma * mu;
                }
                direction(dx_, ds_, dz_);
                const double alpha = std::min(1.0, 0.995 * maxStep(ds_, dz_));
                if (!std::isfinite(alpha) || !(alpha > 0.0))
                {
                    return false;
                }
                for (std::size_t i = 0; i < m_; ++i)
                {
                    x_[i] += alpha * dx_[i];
                }
                for (std::size_t r = 0; r < p_; ++r)
                {
                    s_[r] += alpha * ds_[r];
                    z_[r] += alpha * dz_[r];
                }
                return true;
            }

            /** Newton direction for the complementarity residual rc (rd, rp current, the normal
                matrix factored): dx from the normal equations, then ds and dz. */
            void direction(std::vector<double> &dx, std::vector<double> &ds, std::vector<double> &dz)
            {
                for (std::size_t r = 0; r < p_; ++r)
                {
                    t_[r] = (rc_[r] - z_[r] * rp_[r]) / s_[r];
                }
                for (std::size_t i = 0; i < m_; ++i)
                {
                    dx[i] = -rd_[i];
                }
                rows_.addTransposed(t_, dx);
                normal_.solve(dx);
                for (std::size_t r = 0; r < p_; ++r)
                {
                    ds[r] = -rp_[r] - rows_.row(r, dx);
                    dz[r] = (-rc_[r] - z_[r] * ds[r]) / s_[r];
                }
            }

            /** Largest step in (0, 1] keeping s and z nonnegative. */
            double maxStep(const std::vector<double> &ds, const std::vector<double> &dz) const
            {
                double alpha = 1.0;
                for (std::size_t r = 0; r < p_; ++r)
                {
                    if (ds[r] < 0.0)
                    {
                        alpha = std::min(alpha, -s_[r] / ds[r]);
                    }
                    if (dz[r] < 0.0)
                    {
                        alpha = std::min(alpha, -z_[r] / dz[r]);
                    }
                }
                return alpha;
            }

            const ConstraintRows rows_;
            std::vector<double> &x_;
            const std::size_t m_;  // variables
            const std::size_t p_;  // constraint rows
            Pentadiagonal hessian_, normal_;
            std::vector<double> linear_;
            std::vector<double> s_, z_, rd_, rp_, rc_, t_, dx_, ds_, dz_, dxa_, dsa_, dza_;
        };

        /** Solves one JointProgram from the original values x (in: x0, out: the solution, finite;
            see InteriorPoint). Returns the iterations run. */
        int solveJointProgram(const JointProgram &program, std::vector<double> &x, int maxIterations)
        {
            InteriorPoint solver(program, x);
            return solver.solve(program, maxIterations);
        }

        void checkOptions(const TrajectorySmootherOptions &options)
        {
            auto fail = [](const std::string &what) {
                throw std::invalid_argument("TrajectorySmootherOptions: " + what);
            };
            if (!(options.dt > 0.0) || !std::isfinite(options.dt))
            {
                fail("dt must be finite and > 0");
            }
            if (options.minIntervals < 2 || options.maxIntervals < options.minIntervals)
            {
                fail("need 2 <= minIntervals <= maxIntervals");
            }
            if (!(options.tubeRadius > 0.0) || !std::isfinite(options.tubeRadius))
            {
                fail("tubeRadius must be finite and > 0");
            }
            if (!(options.tubeShrink > 0.0 && options.tubeShrink < 1.0))
            {
                fail("tubeShrink must be in (0, 1)");
            }
            if (options.maxAttempts < 1)
            {
                fail("maxAttempts must be >= 1");
            }
            if (!(options.validationResolution > 0.0) || !std::isfinite(options.validationResolution))
            {
                fail("validationResolution must be finite and > 0");
            }
            if (options.maxEvaluations < 10)
            {
                fail("maxEvaluations must be >= 10");
            }
            if (!(options.velocityMargin >= 0.0 && options.velocityMargin < 0.5))
            {
                fail("velocityMargin must be in [0, 0.5)");
            }
            if (!(options.clearanceMargin >= 0.0) || !std::isfinite(options.clearanceMargin))
            {
                fail("clearanceMargin must be finite and >= 0");
            }
            if (!(options.minImprovement >= 0.0 && options.minImprovement < 1.0))
            {
                fail("minImprovement must be in [0, 1)");
            }
            if (!(options.shrinkWindow >= 0.0))
            {
                fail("shrinkWindow must be >= 0 (+inf allowed)");
            }
        }

        double limitOr(const Eigen::VectorXd &v, std::size_t j, double fallback)
        {
            return v.size() == 0 ? fallback : v[static_cast<Eigen::Index>(j)];
        }

        /** smooth()'s input checks, in order: throws on a malformed trajectory; returns the status
            with which the input is returned unchanged (too few points, zero duration), or none. */
        std::optional<SmoothingStatus> checkTrajectory(const scene::Trajectory &trajectory, const JointLimits &limits)
        {
            const std::size_t points = trajectory.times.size();
            if (trajectory.positions.size() != points)
            {
                throw std::invalid_argument("TrajectorySmoother::smooth: times and positions differ in size");
            }
            if (points == 0)
            {
                return SmoothingStatus::TooFewPoints;
            }
            const Eigen::Index dofIndex = trajectory.positions.front().size();
            const Eigen::Index limitSizes[] = {limits.lower.size(), limits.upper.size(), limits.maxVelocity.size()};
            for (const Eigen::Index s : limitSizes)
            {
                if (s != 0 && s != dofIndex)
                {
                    throw std::invalid_argument("TrajectorySmoother::smooth: dimension differs from the joint limits");
                }
            }
            for (std::size_t i = 0; i < points; ++i)
            {
                if (trajectory.positions[i].size() != dofIndex || !trajectory.positions[i].allFinite() ||
                    !std::isfinite(trajectory.times[i]))
                {
                    throw std::invalid_argument("TrajectorySmoother::smooth: point " + std::to_string(i) +
                                                " has the wrong dimension or is not finite");
                }
            }
            if (points < 3 || dofIndex == 0)
            {
                // Two points are a straight segment: no corner to smooth.
                return SmoothingStatus::TooFewPoints;
            }
            if (trajectory.times.back() == trajectory.times.front())
            {
                return SmoothingStatus::ZeroDuration;
            }
            for (std::size_t i = 1; i < points; ++i)
            {
                if (!(trajectory.times[i] > trajectory.times[i - 1]))
                {
                    throw std::invalid_argument("TrajectorySmoother::smooth: times not strictly increasing");
                }
            }
            return std::nullopt;
        }

        /** The joint limits with every joint's entry (an empty limit vector: unbounded). */
        struct Bounds
        {
            Eigen::VectorXd lower, upper, maxVelocity;
        };

        Bounds boundsOf(const JointLimits &limits, std::size_t dof)
        {
            const auto dofIndex = static_cast<Eigen::Index>(dof);
            Bounds bounds{Eigen::VectorXd(dofIndex), Eigen::VectorXd(dofIndex), Eigen::VectorXd(dofIndex)};
            for (std::size_t j = 0; j < dof; ++j)
            {
                const auto jj = static_cast<Eigen::Index>(j);
                bounds.lower[jj] = limitOr(limits.lower, j, -kInf);
                bounds.upper[jj] = limitOr(limits.upper, j, kInf);
                bounds.maxVelocity[jj] = limitOr(limits.maxVelocity, j, kInf);
            }
            return bounds;
        }

        /** Piecewise linear: inside the bounds iff all its points are. */
        bool insideBounds(const scene::Trajectory &trajectory, const Bounds &bounds)
        {
            for (const Eigen::VectorXd &q : trajectory.positions)
            {
                if ((q.array() < bounds.lower.array()).any() || (q.array() > bounds.upper.array()).any())
                {
                    return false;
                }
            }
            return true;
        }

        /** N = ceil(duration / dt), clamped to [minIntervals, maxIntervals]. */
        std::size_t gridIntervals(double duration, const TrajectorySmootherOptions &options)
        {
            const double wanted = std::ceil(duration / options.dt - 1e-9);
            std::size_t intervals = options.maxIntervals;
            if (wanted < static_cast<double>(options.maxIntervals))
            {
                intervals = std::max(options.minIntervals, static_cast<std::size_t>(std::max(wanted, 0.0)));
            }
            return intervals;
        }

        /** The optimization variables x: the interior grid points q_1 .. q_{N-1} of \a grid. */
        std::vector<double> interiorPoints(const std::vector<Eigen::VectorXd> &grid, std::size_t dof)
        {
            const std::size_t intervals = grid.size() - 1;
            std::vector<double> x((intervals - 1) * dof);
            for (std::size_t k = 1; k < intervals; ++k)
            {
                for (std::size_t j = 0; j < dof; ++j)
                {
                    x[(k - 1) * dof + j] = grid[k][static_cast<Eigen::Index>(j)];
                }
            }
            return x;
        }

        /** Clearance targets from the original: no closer than it was, nor than the margin requires. */
        void setClearanceTargets(Problem &problem, const ClearanceFn &clearance,
                                 const std::vector<Eigen::VectorXd> &original, double margin)
        {
            problem.clearance = &clearance;
            problem.clearanceTarget.resize(problem.intervals - 1);
            for (std::size_t k = 1; k < problem.intervals; ++k)
            {
                const double c = clearance(original[k], problem.times[k], problem.clearanceGradient);
                ++problem.clearanceEvaluations;
                problem.clearanceTarget[k - 1] = std::min(margin, c);
            }
        }

        /** The attempt's result \a x as grid points between the fixed ends, clamped to the box
            [lb, ub] against any bound overshoot of the solver. */
        void gridCandidate(const Problem &problem, const std::vector<double> &x, const std::vector<double> &lb,
                           const std::vector<double> &ub, std::vector<Eigen::VectorXd> &candidate)
        {
            candidate.front() = problem.first;
            candidate.back() = problem.last;
            for (std::size_t k = 1; k < problem.intervals; ++k)
            {
                candidate[k].resize(static_cast<Eigen::Index>(problem.dof));
                for (std::size_t j = 0; j < problem.dof; ++j)
                {
                    const std::size_t i = (k - 1) * problem.dof + j;
                    candidate[k][static_cast<Eigen::Index>(j)] = std::clamp(x[i], lb[i], ub[i]);
                }
            }
        }

        /** Every interior grid step within the true velocity limit vmax_j * h. */
        bool stepsWithinLimits(const Problem &problem, const std::vector<double> &x, const Eigen::VectorXd &maxVelocity,
                               double h)
        {
            for (std::size_t k = 0; k < problem.intervals; ++k)
            {
                for (std::size_t j = 0; j < problem.dof; ++j)
                {
                    const auto jj = static_cast<Eigen::Index>(j);
                    if (std::abs(problem.point(x.data(), k + 1, j) - problem.point(x.data(), k, j)) >
                        maxVelocity[jj] * h)
                    {
                        return false;
                    }
                }
            }
            return true;
        }

        /** One attempt's optimization from \a x0 inside the box [lb, ub]: L-BFGS stages with rising
            penalty weights, each warm-started from the previous one's best point, sharing
            maxEvaluations; stops raising the weight once the true velocity limits hold. */
        std::vector<double> optimizeInTube(Problem &problem, const std::vector<double> &x0,
                                           const std::vector<double> &lb, const std::vector<double> &ub,
                                           const Eigen::VectorXd &maxVelocity, double h,
                                           const TrajectorySmootherOptions &options)
        {
            // Penalty weights of the stages. A weight mu leaves an excess of about |gradient of the
            // cost| / (2 mu) <= 4 vmax h / (2 mu), which the last weights push far below the margin
            // velocityMargin * vmax * h.
            const double weights[] = {1e1, 1e3, 1e5, 1e7};
            const int stages = static_cast<int>(sizeof(weights) / sizeof(weights[0]));
            const std::size_t n = x0.size();
            std::vector<double> x = x0;
            int remaining = options.maxEvaluations;
            for (int s = 0; s < stages && remaining > 0; ++s)
            {
                problem.weight = weights[s];
                problem.budget = std::max(1, remaining / (stages - s));
                problem.bestValue = kInf;
                problem.best = x;
                problem.opt = nlopt_create(NLOPT_LD_LBFGS, static_cast<unsigned>(n));
                nlopt_set_lower_bounds(problem.opt, lb.data());
                nlopt_set_upper_bounds(problem.opt, ub.data());
                nlopt_set_min_objective(problem.opt, &Problem::objective, &problem);
                nlopt_set_maxeval(problem.opt, problem.budget);
                nlopt_set_ftol_rel(problem.opt, 1e-12);
                nlopt_set_xtol_rel(problem.opt, 1e-12);
                const int before = problem.evaluations;
                double value = 0.0;
                nlopt_optimize(problem.opt, x.data(), &value);  // the best point seen is used, see Problem
                nlopt_destroy(problem.opt);
                problem.opt = nullptr;
                if (problem.error)
                {
                    std::rethrow_exception(problem.error);
                }
                remaining -= problem.evaluations - before;
                x = problem.best;
                if (stepsWithinLimits(problem, x, maxVelocity, h))
                {
                    break;
                }
            }
            return x;
        }

        /** SmoothingMethod::BandedQp for one attempt: each joint's JointProgram in the box [lb, ub]
            (the tube and the position bounds) with the tightened step of \a problem (or one
            closer to the true limit where that is infeasible), solved from the original \a x0
            and moved onto its constraints exactly; a joint with no feasible step below the true
            limit keeps the original (which then fails the true limits: the original is over them
            by rounding). Writes the grid points to \a candidate; returns the
            interior-point iterations over the joints. */
        int smoothJointwise(const Problem &problem, const std::vector<double> &x0, const std::vector<double> &lb,
                            const std::vector<double> &ub, const Eigen::VectorXd &maxVelocity, double h,
                            int maxIterations, std::vector<Eigen::VectorXd> &candidate)
        {
            const std::size_t dof = problem.dof;
            const std::size_t m = problem.intervals - 1;
            candidate.front() = problem.first;
            candidate.back() = problem.last;
            for (std::size_t k = 1; k < problem.intervals; ++k)
            {
                candidate[k].resize(static_cast<Eigen::Index>(dof));
            }
            int iterations = 0;
            JointProgram program;
            program.lower.resize(m);
            program.upper.resize(m);
            std::vector<double> original(m), x(m), lo, hi;
            for (std::size_t j = 0; j < dof; ++j)
            {
                const auto jj = static_cast<Eigen::Index>(j);
                program.first = problem.first[jj];
                program.last = problem.last[jj];
                for (std::size_t i = 0; i < m; ++i)
                {
                    original[i] = x0[i * dof + j];
                    program.lower[i] = lb[i * dof + j];
                    program.upper[i] = ub[i * dof + j];
                }
                x = original;
                // The tightened step first; where it leaves no feasible point (a joint moving at its
                // limit nearly all the time, the tube too narrow to make up the margin), a step
                // closer to the true limit, still below it by more than rounding.
                const double trueStep = maxVelocity[jj] * h;
                const double steps[] = {problem.stepLimit[jj], trueStep * (1.0 - 1e-6), trueStep * (1.0 - 1e-12)};
                bool feasible = false;
                for (const double step : steps)
                {
                    program.step = step;
                    feasible = reachableIntervals(program, lo, hi);
                    if (feasible)
                    {
                        break;
                    }
                }
                if (feasible)
                {
                    iterations += solveJointProgram(program, x, maxIterations);
                    if (!std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); }))
                    {
                        x = original;
                    }
                    makeFeasible(program, lo, hi, x);
                }
                for (std::size_t i = 0; i < m; ++i)
                {
                    candidate[i + 1][jj] = x[i];
                }
            }
            return iterations;
        }

        /** True velocity limits of the grid \a candidate, on the times the caller will see. */
        bool respectsVelocityLimits(const std::vector<double> &times, const std::vector<Eigen::VectorXd> &candidate,
                                    const Eigen::VectorXd &maxVelocity)
        {
            bool ok = true;
            for (std::size_t k = 0; k + 1 < times.size() && ok; ++k)
            {
                const double step = times[k + 1] - times[k];
                const Eigen::VectorXd d = (candidate[k + 1] - candidate[k]).cwiseAbs();
                ok = (d.array() <= maxVelocity.array() * step).all();
            }
            return ok;
        }

        /** Dense validation of the linear interpolation between grid points with the state check,
            every \a resolution seconds; the endpoints are the original's and are not re-checked.
            \a q is the scratch the checked configurations are written to. Without \a failures it
            stops at the first invalid sample; with them it goes on to the next grid interval and
            records the time of each interval's first invalid sample (where to shrink the tube). */
        bool validatesDensely(const std::vector<double> &times, const std::vector<Eigen::VectorXd> &candidate,
                              const StateValidityFn &isValid, double resolution, Eigen::VectorXd &q, int &stateChecks,
                              std::vector<double> *failures)
        {
            bool all = true;
            for (std::size_t k = 0; k + 1 < times.size() && (all || failures != nullptr); ++k)
            {
                const double t0 = times[k];
                const double t1 = times[k + 1];
                const double steps = std::max(1.0, std::ceil((t1 - t0) / resolution - 1e-9));
                const int count = static_cast<int>(steps);
                // Samples i / count of the interval, i < count: its end is the next interval's
                // first sample (or the fixed end point).
                bool ok = true;
                for (int i = (k == 0 ? 1 : 0); i < count && ok; ++i)
                {
                    const double s = static_cast<double>(i) / steps;
                    const double t = t0 + s * (t1 - t0);
                    q = (1.0 - s) * candidate[k] + s * candidate[k + 1];
                    ++stateChecks;
                    ok = isValid(q, t);
                    if (!ok && failures != nullptr)
                    {
                        failures->push_back(t);
                    }
                }
                all = all && ok;
            }
            return all;
        }

        /** After a failed attempt: the tube radii of the grid points within \a window seconds of
            a failure time shrink by \a shrink (all of them without failure times: a velocity
            limit failed, or the window is infinite). */
        void shrinkTube(const std::vector<double> &times, const std::vector<double> &failures, double window,
                        double shrink, std::vector<double> &radii)
        {
            const std::size_t intervals = times.size() - 1;
            if (failures.empty() || !std::isfinite(window))
            {
                for (double &r : radii)
                {
                    r *= shrink;
                }
                return;
            }
            std::vector<char> near(intervals + 1, 0);
            const double start = times.front();
            const double h = (times.back() - start) / static_cast<double>(intervals);
            for (const double f : failures)
            {
                const double first = std::max(0.0, std::ceil((f - window - start) / h - 1e-9));
                const double last =
                    std::min(static_cast<double>(intervals), std::floor((f + window - start) / h + 1e-9));
                for (auto k = static_cast<std::size_t>(first); static_cast<double>(k) <= last; ++k)
                {
                    near[k] = 1;
                }
            }
            for (std::size_t k = 0; k <= intervals; ++k)
            {
                if (near[k] != 0)
                {
                    radii[k] *= shrink;
                }
            }
        }
    }  // namespace

    double accelerationCost(const scene::Trajectory &trajectory, std::size_t intervals)
    {
        if (trajectory.times.size() < 2 || trajectory.positions.size() != trajectory.times.size() || intervals < 2)
        {
            return 0.0;
        }
        const double start = trajectory.times.front();
        const double end = trajectory.times.back();
        if (!(end > start))
        {
            return 0.0;
        }
        const std::vector<double> times = gridTimes(start, end, intervals);
        std::vector<Eigen::VectorXd> q(times.size());
        for (std::size_t k = 0; k < times.size(); ++k)
        {
            scene::interpolate(trajectory, times[k], q[k]);
        }
        return gridCost(q, (end - start) / static_cast<double>(intervals));
    }

    TrajectorySmoother::TrajectorySmoother(JointLimits limits, StateValidityFn isValid, ClearanceFn clearance,
                                           const TrajectorySmootherOptions &options)
      : limits_(std::move(limits)), isValid_(std::move(isValid)), clearance_(std::move(clearance)), options_(options)
    {
        if (!isValid_)
        {
            throw std::invalid_argument("TrajectorySmoother: a state check is required");
        }
        checkOptions(options_);
        const Eigen::Index sizes[] = {limits_.lower.size(), limits_.upper.size(), limits_.maxVelocity.size()};
        Eigen::Index dof = 0;
        for (const Eigen::Index s : sizes)
        {
            if (s != 0 && dof != 0 && s != dof)
            {
                throw std::invalid_argument("TrajectorySmoother: joint limit vectors of different sizes");
            }
            dof = std::max(dof, s);
        }
        for (Eigen::Index j = 0; j < limits_.lower.size(); ++j)
        {
            if (std::isnan(limits_.lower[j]))
            {
                throw std::invalid_argument("TrajectorySmoother: NaN lower bound");
            }
        }
        for (Eigen::Index j = 0; j < limits_.upper.size(); ++j)
        {
            const double lower = limits_.lower.size() == 0 ? -kInf : limits_.lower[j];
            if (std::isnan(limits_.upper[j]) || limits_.upper[j] < lower)
            {
                throw std::invalid_argument("TrajectorySmoother: upper bound below lower bound (or NaN)");
            }
        }
        for (Eigen::Index j = 0; j < limits_.maxVelocity.size(); ++j)
        {
            if (!(limits_.maxVelocity[j] > 0.0))
            {
                throw std::invalid_argument("TrajectorySmoother: maxVelocity must be > 0");
            }
        }
    }

    SmoothingResult TrajectorySmoother::smooth(const scene::Trajectory &trajectory) const
    {
        SmoothingResult result;
        result.trajectory = trajectory;
        if (const std::optional<SmoothingStatus> unchanged = checkTrajectory(trajectory, limits_))
        {
            result.status = *unchanged;
            return result;
        }
        const Eigen::Index dofIndex = trajectory.positions.front().size();
        const std::size_t dof = static_cast<std::size_t>(dofIndex);
        const Bounds bounds = boundsOf(limits_, dof);
        if (!insideBounds(trajectory, bounds))
        {
            result.status = SmoothingStatus::OutOfBounds;
            return result;
        }

        // ---- grid ----------------------------------------------------------------------------
        const double start = trajectory.times.front();
        const double end = trajectory.times.back();
        const double duration = end - start;
        const std::size_t intervals = gridIntervals(duration, options_);
        const double h = duration / static_cast<double>(intervals);
        result.gridIntervals = intervals;

        Problem problem;
        problem.dof = dof;
        problem.intervals = intervals;
        problem.times = gridTimes(start, end, intervals);
        problem.first = trajectory.positions.front();
        problem.last = trajectory.positions.back();
        problem.stepLimit = (1.0 - options_.velocityMargin) * bounds.maxVelocity * h;
        problem.q.resize(dofIndex);

        std::vector<Eigen::VectorXd> original(intervals + 1);
        for (std::size_t k = 0; k <= intervals; ++k)
        {
            scene::interpolate(trajectory, problem.times[k], original[k]);
        }
        // Exactly the caller's endpoints (interpolate returns them, but be explicit).
        original.front() = problem.first;
        original.back() = problem.last;
        result.costBefore = gridCost(original, h);
        result.costAfter = result.costBefore;
        if (!(result.costBefore > 0.0))
        {
            // Already straight at constant speed on the grid.
            result.status = SmoothingStatus::NoImprovement;
            return result;
        }

        const std::vector<double> x0 = interiorPoints(original, dof);
        const std::size_t n = x0.size();
        if (clearance_)
        {
            setClearanceTargets(problem, clearance_, original, options_.clearanceMargin);
        }

        // ---- attempts: optimize in a tube, then the true limits and the state check judge ------
        std::vector<double> lb(n);
        std::vector<double> ub(n);
        std::vector<Eigen::VectorXd> candidate(intervals + 1);
        const bool useQp = options_.method == SmoothingMethod::BandedQp && !clearance_;
        // Tube radius per grid point: shrinks where validation failed (Options::shrinkWindow).
        std::vector<double> radii(intervals + 1, options_.tubeRadius);
        std::vector<double> failures;
        SmoothingStatus failure = SmoothingStatus::NoImprovement;
        for (int attempt = 0; attempt < options_.maxAttempts; ++attempt)
        {
            ++result.attempts;
            // Tube around the original at the same time, intersected with the joint bounds.
            for (std::size_t i = 0; i < n; ++i)
            {
                const auto jj = static_cast<Eigen::Index>(i % dof);
                const double radius = radii[i / dof + 1];
                lb[i] = std::max(bounds.lower[jj], x0[i] - radius);
                ub[i] = std::min(bounds.upper[jj], x0[i] + radius);
            }
            if (useQp)
            {
                result.objectiveEvaluations +=
                    smoothJointwise(problem, x0, lb, ub, bounds.maxVelocity, h, options_.maxEvaluations, candidate);
            }
            else
            {
                const std::vector<double> x = optimizeInTube(problem, x0, lb, ub, bounds.maxVelocity, h, options_);
                gridCandidate(problem, x, lb, ub, candidate);
            }
            const double cost = gridCost(candidate, h);
            if (!(cost < result.costBefore * (1.0 - options_.minImprovement)))
            {
                // A smaller tube cannot do better than this one did.
                failure = SmoothingStatus::NoImprovement;
                break;
            }
            // Where the state check fails matters only if another attempt follows and the tube
            // shrinks locally.
            const bool locate = attempt + 1 < options_.maxAttempts && std::isfinite(options_.shrinkWindow);
            failures.clear();
            if (!respectsVelocityLimits(problem.times, candidate, bounds.maxVelocity) ||
                !validatesDensely(problem.times, candidate, isValid_, options_.validationResolution, problem.q,
                                  result.stateChecks, locate ? &failures : nullptr))
            {
                ++result.validationFailures;
                failure = SmoothingStatus::ValidationFailed;
                shrinkTube(problem.times, failures, options_.shrinkWindow, options_.tubeShrink, radii);
                continue;
            }

            result.trajectory.times = problem.times;
            result.trajectory.positions = candidate;
            result.smoothed = true;
            result.status = SmoothingStatus::Smoothed;
            result.costAfter = cost;
            result.tubeRadius = *std::min_element(radii.begin() + 1, radii.end() - 1);
            break;
        }
        result.objectiveEvaluations += problem.evaluations;
        result.clearanceEvaluations = problem.clearanceEvaluations;
        if (!result.smoothed)
        {
            // A validation failure is the reason even if a smaller tube then gained too little.
            result.status = result.validationFailures > 0 ? SmoothingStatus::ValidationFailed : failure;
        }
        return result;
    }
}  // namespace stamp::tamp
