// SPDX-License-Identifier: BSD-3-Clause
// TrajectorySmoother's two methods side by side (SmoothingMethod::Lbfgs, the L-BFGS penalty method
// used up to 7fe2156, and SmoothingMethod::BandedQp): CPU per smooth() call and the acceleration
// cost ratio costAfter / costBefore, on the same inputs, interleaved A/B so that load on the machine
// affects both alike. The state check accepts everything: this measures the optimization, and the
// statuses are those of the optimization alone (the planner's state check only rejects more).
//
// Inputs: either a text file of the trajectories handed to smooth() (--input FILE; one block per
// call: "T dof points", "L|U|V count values..." for the limits, "O dt minIntervals maxIntervals
// tubeRadius tubeShrink maxAttempts validationResolution maxEvaluations velocityMargin
// minImprovement", "P t q..." per point; other lines are ignored), or --synthetic K random
// piecewise-linear 10-DoF trajectories with corners like the planner's (moves of 0.5-3 s at up to
// 0.9 of the velocity limit, one in four a wait) and the planner's smoothing options.
#include <stamp/tamp/TrajectorySmoother.h>

#include "BenchmarkStats.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace stamp::tamp;
using stamp::scene::Trajectory;

namespace
{
    struct Case
    {
        Trajectory trajectory;
        JointLimits limits;
        TrajectorySmootherOptions options;
    };

    Eigen::VectorXd readVector(std::istringstream &in)
    {
        long n = 0;
        in >> n;
        Eigen::VectorXd v(n);
        for (long i = 0; i < n; ++i)
        {
            std::string word;
            in >> word;
            v[i] = std::strtod(word.c_str(), nullptr);  // accepts inf
        }
        return v;
    }

    std::vector<Case> readCases(const std::string &path)
    {
        std::ifstream file(path);
        if (!file)
        {
            throw std::runtime_error(path + ": cannot open");
        }
        std::vector<Case> cases;
        std::string line;
        long lineNumber = 0;
        while (std::getline(file, line))
        {
            ++lineNumber;
            std::istringstream in(line);
            std::string tag;
            in >> tag;
            if (tag == "T")
            {
                cases.emplace_back();
            }
            else if (cases.empty() && (tag == "L" || tag == "U" || tag == "V" || tag == "O" || tag == "P"))
            {
                throw std::runtime_error(path + ":" + std::to_string(lineNumber) + ": " + tag + " before T");
            }
            else if (tag == "L")
            {
                cases.back().limits.lower = readVector(in);
            }
            else if (tag == "U")
            {
                cases.back().limits.upper = readVector(in);
            }
            else if (tag == "V")
            {
                cases.back().limits.maxVelocity = readVector(in);
            }
            else if (tag == "O")
            {
                TrajectorySmootherOptions &o = cases.back().options;
                in >> o.dt >> o.minIntervals >> o.maxIntervals >> o.tubeRadius >> o.tubeShrink >> o.maxAttempts >>
                    o.validationResolution >> o.maxEvaluations >> o.velocityMargin >> o.minImprovement;
            }
            else if (tag == "P")
            {
                Trajectory &t = cases.back().trajectory;
                double time = 0.0;
                in >> time;
                std::vector<double> q;
                double v = 0.0;
                while (in >> v)
                {
                    q.push_back(v);
                }
                t.times.push_back(time);
                t.positions.emplace_back(
                    Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size())));
            }
            if (!in && !in.eof())
            {
                throw std::runtime_error(path + ":" + std::to_string(lineNumber) + ": unreadable line");
            }
        }
        return cases;
    }

    std::vector<Case> syntheticCases(int count)
    {
        std::mt19937 rng(20261224);
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        std::vector<Case> cases(static_cast<std::size_t>(count));
        const Eigen::Index dof = 10;
        for (Case &c : cases)
        {
            c.limits.lower = Eigen::VectorXd::Constant(dof, -6.0);
            c.limits.upper = Eigen::VectorXd::Constant(dof, 6.0);
            c.limits.maxVelocity = Eigen::VectorXd::Constant(dof, 1.0);
            c.options.maxEvaluations = 400;  // the planner's (PostProcessingOptions)
            c.options.maxAttempts = 2;
            const int segments = 2 + static_cast<int>(10.0 * unit(rng));
            Eigen::VectorXd q = Eigen::VectorXd::Zero(dof);
            double t = 0.0;
            c.trajectory.times.push_back(t);
            c.trajectory.positions.push_back(q);
            for (int s = 0; s < segments; ++s)
            {
                const double duration = 0.5 + 2.5 * unit(rng);
                const bool wait = unit(rng) < 0.25;
                for (Eigen::Index j = 0; j < dof && !wait; ++j)
                {
                    q[j] = std::clamp(q[j] + (2.0 * unit(rng) - 1.0) * 0.9 * duration, -5.0, 5.0);
                }
                t += duration;
                c.trajectory.times.push_back(t);
                c.trajectory.positions.push_back(q);
            }
        }
        return cases;
    }

    using stamp::benchmarks::quantile;
    using stamp::benchmarks::threadCpuSeconds;

    const char *statusName(SmoothingStatus s)
    {
        switch (s)
        {
            case SmoothingStatus::Smoothed:
                return "Smoothed";
            case SmoothingStatus::TooFewPoints:
                return "TooFewPoints";
            case SmoothingStatus::ZeroDuration:
                return "ZeroDuration";
            case SmoothingStatus::OutOfBounds:
                return "OutOfBounds";
            case SmoothingStatus::NoImprovement:
                return "NoImprovement";
            case SmoothingStatus::ValidationFailed:
                return "ValidationFailed";
        }
        return "?";
    }

    struct Tally
    {
        std::vector<double> cpu, ratio;
        int statuses[6]{};
        double evaluations{0.0};
    };
}  // namespace

int main(int argc, char **argv)
{
    std::string input;
    int synthetic = 0;
    int repeat = 3;
    std::string csv;
    for (int i = 1; i < argc; ++i)
    {
        const std::string a = argv[i];
        if (a == "--input" && i + 1 < argc)
        {
            input = argv[++i];
        }
        else if (a == "--synthetic" && i + 1 < argc)
        {
            synthetic = std::atoi(argv[++i]);
        }
        else if (a == "--repeat" && i + 1 < argc)
        {
            repeat = std::max(1, std::atoi(argv[++i]));
        }
        else if (a == "--csv" && i + 1 < argc)
        {
            csv = argv[++i];
        }
        else
        {
            std::cerr << "usage: smoother_benchmark (--input FILE | --synthetic K) [--repeat R] [--csv FILE]\n";
            return 2;
        }
    }
    if (input.empty() == (synthetic <= 0))
    {
        std::cerr << "smoother_benchmark: give exactly one of --input FILE and --synthetic K\n";
        return 2;
    }
    std::vector<Case> cases;
    try
    {
        cases = input.empty() ? syntheticCases(synthetic) : readCases(input);
    }
    catch (const std::exception &e)
    {
        std::cerr << "smoother_benchmark: " << e.what() << "\n";
        return 2;
    }

    const SmoothingMethod methods[2] = {SmoothingMethod::Lbfgs, SmoothingMethod::BandedQp};
    const char *names[2] = {"Lbfgs", "BandedQp"};
    Tally tally[2];
    std::vector<double> speedup, costQuotient;
    std::ofstream out;
    if (!csv.empty())
    {
        out.open(csv);
        out.precision(17);
        out << "case,dof,intervals,method,status,cost_before,cost_after,cpu_s,evaluations\n";
    }
    const auto alwaysValid = [](const Eigen::VectorXd &, double) { return true; };
    for (std::size_t c = 0; c < cases.size(); ++c)
    {
        double cpu[2] = {1e300, 1e300};
        SmoothingResult results[2];
        for (int r = 0; r < repeat; ++r)
        {
            for (int m = 0; m < 2; ++m)  // interleaved: the minimum over the repeats of each
            {
                TrajectorySmootherOptions options = cases[c].options;
                options.method = methods[m];
                const TrajectorySmoother smoother(cases[c].limits, alwaysValid, {}, options);
                const double t0 = threadCpuSeconds();
                results[m] = smoother.smooth(cases[c].trajectory);
                cpu[m] = std::min(cpu[m], threadCpuSeconds() - t0);
            }
        }
        for (int m = 0; m < 2; ++m)
        {
            const SmoothingResult &res = results[m];
            tally[m].cpu.push_back(cpu[m]);
            ++tally[m].statuses[static_cast<int>(res.status)];
            tally[m].evaluations += res.objectiveEvaluations;
            if (res.costBefore > 0.0)
            {
                tally[m].ratio.push_back(res.costAfter / res.costBefore);
            }
            if (out)
            {
                out << c << "," << cases[c].trajectory.positions.front().size() << "," << res.gridIntervals << ","
                    << names[m] << "," << statusName(res.status) << "," << res.costBefore << "," << res.costAfter << ","
                    << cpu[m] << "," << res.objectiveEvaluations << "\n";
            }
        }
        speedup.push_back(cpu[0] / cpu[1]);
        if (results[0].costAfter > 0.0)
        {
            costQuotient.push_back(results[1].costAfter / results[0].costAfter);
        }
    }

    std::printf("%zu smooth() calls, minimum CPU of %d interleaved repeats each, state check accepting all\n",
                cases.size(), repeat);
    for (int m = 0; m < 2; ++m)
    {
        double total = 0.0;
        for (const double v : tally[m].cpu)
        {
            total += v;
        }
        std::printf(
            "%-9s CPU per call: median %.3f ms, p90 %.3f ms, max %.3f ms, total %.3f s; "
            "costAfter/costBefore: median %.4f, worst %.4f; evaluations per call %.1f\n",
            names[m], 1e3 * quantile(tally[m].cpu, 0.5), 1e3 * quantile(tally[m].cpu, 0.9),
            1e3 * quantile(tally[m].cpu, 1.0), total, quantile(tally[m].ratio, 0.5), quantile(tally[m].ratio, 1.0),
            tally[m].evaluations / static_cast<double>(cases.size()));
        std::printf("%-9s statuses:", names[m]);
        for (int s = 0; s < 6; ++s)
        {
            if (tally[m].statuses[s] > 0)
            {
                std::printf(" %s %d", statusName(static_cast<SmoothingStatus>(s)), tally[m].statuses[s]);
            }
        }
        std::printf("\n");
    }
    std::printf(
        "per call Lbfgs CPU / BandedQp CPU: median %.2f, min %.2f; BandedQp costAfter / Lbfgs costAfter: "
        "median %.4f, max %.4f\n",
        quantile(speedup, 0.5), quantile(speedup, 0.0), quantile(costQuotient, 0.5), quantile(costQuotient, 1.0));
    return 0;
}
