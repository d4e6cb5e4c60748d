// SPDX-License-Identifier: BSD-3-Clause
// Benchmark of ompl_st::STRRT on the space-time demo problems, with ompl::tools::Benchmark.
//
// Planners per problem:
//   STRRT         first-solution mode (returns at the first connection)
//   STRRTanytime  optimize = true, runs until the time limit, lowering the arrival time
//   RRTfixedT     what a user without a space-time planner might try: OMPL's RRT on the same
//                 space-time space, with the arrival time guessed in advance (GoalState at
//                 DemoProblem::baselineArrival, time bounded to [start, baselineArrival] so that
//                 uniform samples are useful). Linear nearest neighbours, because Eq. 5 is directed
//                 and GNAT needs a metric. (RRTConnect is no option: its goal tree would need the
//                 reversed distance, which OMPL's planners do not know about; measured, it finds no
//                 exact solution within 1 s even on "1d".)
//
// Extra per-run columns (postRunEvent): time to first solution, first / final arrival, time to
// within 10 percent of the best known travel time (nan = never), valid (independent validatePath on the
// final path), valid100x (the problem's own validity checker, every motion 100x finer than its
// motion validator checks: checkFiner). Run i uses seed base + i (STRRT's "seed" parameter). OMPL's global RNG, used by RRT
// and by the goals' samplers, is seeded once with the base seed before anything else.
//
//   ompl_st_benchmark [--problem NAME[,NAME...]] [--planners P[,P...]] [--runs N] [--time S] [--seed N]
//                     [--out DIR] [--quick] [--param NAME=VALUE ...]
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ompl_st/STRRT.h"
#include "problems/SpaceTimeDemoProblems.h"

namespace ompl_st::demo
{
    namespace
    {
        namespace ob = ompl::base;
        namespace og = ompl::geometric;
        constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

        const char *const kFirstSolution = "STRRT";
        const char *const kAnytime = "STRRTanytime";
        const char *const kBaseline = "RRTfixedT";

        struct Options
        {
            std::vector<std::string> problems;  // empty: all
            std::vector<std::string> planners;  // empty: all
            unsigned int runs{100};
            double time{1.0};
            unsigned int seed{1};
            std::string out;
            bool quick{false};
            std::vector<std::pair<std::string, std::string>> params;  // --param name=value, both STRRTs
        };

        [[noreturn]] void usage(const char *argv0, const std::string &error, int code = 2)
        {
            std::fprintf(
                code == 0 ? stdout : stderr,
                "%s%s%susage: %s [--problem NAME[,NAME...]] [--planners P[,P...]] [--runs N] [--time S] [--seed N] "
                "[--out DIR] [--quick] [--param NAME=VALUE ...]\n"
                "  --runs N     runs per planner (default 100; --quick: 10)\n"
                "  --time S     seconds per run (default 1.0; --quick: 0.2)\n"
                "  --seed N     base seed, run i uses N + i (default 1)\n"
                "  --out DIR    write <problem>.log (OMPL format) and summary.md into DIR\n"
                "  --problem    demo problems, comma-separated (default: all)\n"
                "  --planners   of STRRT, STRRTanytime, RRTfixedT, comma-separated (default: all)\n"
                "  --param N=V  set STRRT parameter N to V (both STRRT planners; repeatable)\n",
                error.empty() ? "" : argv0, error.empty() ? "" : ": ", error.empty() ? "" : (error + "\n").c_str(),
                argv0);
            std::exit(code);
        }

        std::vector<std::string> split(const std::string &list)
        {
            std::vector<std::string> out;
            std::stringstream in(list);
            for (std::string item; std::getline(in, item, ',');)
                if (!item.empty())
                    out.push_back(item);
            return out;
        }

        bool wanted(const std::vector<std::string> &list, const std::string &name)
        {
            return list.empty() || std::find(list.begin(), list.end(), name) != list.end();
        }

        Options parse(int argc, char **argv)
        {
            Options o;
            bool runsGiven = false, timeGiven = false;
            for (int i = 1; i < argc; ++i)
            {
                const std::string arg = argv[i];
                if (arg == "--quick")
                {
                    o.quick = true;
                    continue;
                }
                if (arg == "--help" || arg == "-h")
                    usage(argv[0], "", 0);
                if (i + 1 >= argc)
                    usage(argv[0], "missing value for '" + arg + "'");
                const std::string value = argv[++i];
                try
                {
                    std::size_t used = value.size();
                    if (arg == "--problem")
                        o.problems = split(value);
                    else if (arg == "--planners")
                        o.planners = split(value);
                    else if (arg == "--out")
                        o.out = value;
                    else if (arg == "--param")
                    {
                        const std::size_t eq = value.find('=');
                        if (eq == std::string::npos || eq == 0)
                            throw std::invalid_argument(value);
                        o.params.emplace_back(value.substr(0, eq), value.substr(eq + 1));
                    }
                    else if (arg == "--runs")
                    {
                        const unsigned long n = std::stoul(value, &used);
                        if (n == 0 || n > 1000000)
                            throw std::out_of_range(value);
                        o.runs = static_cast<unsigned int>(n);
                        runsGiven = true;
                    }
                    else if (arg == "--time")
                    {
                        o.time = std::stod(value, &used);
                        if (!(o.time > 0.0) || !std::isfinite(o.time))
                            throw std::out_of_range(value);
                        timeGiven = true;
                    }
                    else if (arg == "--seed")
                    {
                        const unsigned long s = std::stoul(value, &used);
                        if (s == 0 || s > 0xfff00000UL)  // room for base + run index
                            throw std::out_of_range(value);
                        o.seed = static_cast<unsigned int>(s);
                    }
                    else
                        usage(argv[0], "unknown argument '" + arg + "'");
                    if (used != value.size())
                        throw std::invalid_argument(value);
                }
                catch (const std::logic_error &)
                {
                    usage(argv[0], "invalid value '" + value + "' for " + arg);
                }
            }
            if (o.quick)
            {
                if (!runsGiven)
                    o.runs = 10;
                if (!timeGiven)
                    o.time = 0.2;
            }
            const auto names = problemNames();
            for (const std::string &problem : o.problems)
                if (std::find(names.begin(), names.end(), problem) == names.end())
                    usage(argv[0], "unknown problem '" + problem + "'");
            for (const std::string &planner : o.planners)
                if (planner != kFirstSolution && planner != kAnytime && planner != kBaseline)
                    usage(argv[0], "unknown planner '" + planner + "'");
            return o;
        }

        /** What the summary needs of one run (the log has everything). */
        struct RunRecord
        {
            bool solved{false};
            double firstTime{kNaN};
            double firstArrival{kNaN};
            double finalArrival{kNaN};
            double within10{kNaN};
            bool valid{false};
            bool valid100{false};
        };

        std::string str(double v)
        {
            if (!std::isfinite(v))
                return "nan";  // ompl_benchmark_statistics stores nan as NULL
            std::ostringstream s;
            s.precision(10);
            s << v;
            return s.str();
        }

        /** The exact solution with the earliest arrival (ProblemDefinition orders solutions by its
            own criteria, which need not be the arrival time for every planner). */
        const og::PathGeometric *earliestExactSolution(const ob::ProblemDefinition &pdef)
        {
            const og::PathGeometric *best = nullptr;
            double bestArrival = std::numeric_limits<double>::infinity();
            for (const ob::PlannerSolution &s : pdef.getSolutions())
            {
                if (s.approximate_ || !s.path_)
                    continue;
                const auto *path = s.path_->as<og::PathGeometric>();
                if (path->getStateCount() == 0)
                    continue;
                const double t = SpaceTimeStateSpace::getStateTime(path->getState(path->getStateCount() - 1));
                if (t < bestArrival)
                {
                    bestArrival = t;
                    best = path;
                }
            }
            return best;
        }

        double median(std::vector<double> v)
        {
            v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
            if (v.empty())
                return kNaN;
            std::sort(v.begin(), v.end());
            const std::size_t n = v.size();
            return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
        }

        std::string cell(double v, int precision)
        {
            if (!std::isfinite(v))
                return "-";
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.*f", precision, v);
            return buf;
        }

        struct PlannerSummary
        {
            std::string planner;
            std::vector<RunRecord> runs;
        };

        struct ProblemSummary
        {
            std::string problem;
            double startTime;
            double bestKnown;
            double baseline;
            bool optimumKnown;
            std::vector<PlannerSummary> planners;
        };

        ProblemSummary benchmarkProblem(const std::string &name, const Options &o)
        {
            DemoProblem problem = makeProblem(name);
            og::SimpleSetup ss(problem.si);
            ss.getProblemDefinition()->addStartState(problem.pdef->getStartState(0));
            ss.setGoal(makeGoal(problem));
            const ob::ProblemDefinitionPtr &pdef = ss.getProblemDefinition();

            auto first = std::make_shared<STRRT>(problem.si);
            first->setName(kFirstSolution);
            first->setOptimize(false);
            auto anytime = std::make_shared<STRRT>(problem.si);
            anytime->setName(kAnytime);
            anytime->setOptimize(true);
            for (const auto &[key, value] : o.params)
                for (const auto &planner : {first, anytime})
                    if (!planner->params().setParam(key, value))
                        throw std::runtime_error("STRRT parameter " + key + " does not take '" + value + "'");
            auto baseline = std::make_shared<og::RRT>(problem.si);
            baseline->setName(kBaseline);
            baseline->setNearestNeighbors<ompl::NearestNeighborsLinear>();

            ompl::tools::Benchmark bench(ss, "ompl_st_" + name);
            bench.addExperimentParameter("best known arrival", "REAL", str(problem.bestKnownArrival));
            bench.addExperimentParameter("lower bound arrival", "REAL", str(problem.lowerBoundArrival));
            bench.addExperimentParameter("baseline arrival", "REAL", str(problem.baselineArrival));
            bench.addExperimentParameter("base seed", "INTEGER", std::to_string(o.seed));
            // The baseline must come last: its planner-switch event bounds the time of the shared
            // space, which has no way back to "unbounded".
            if (wanted(o.planners, kFirstSolution))
                bench.addPlanner(first);
            if (wanted(o.planners, kAnytime))
                bench.addPlanner(anytime);
            if (wanted(o.planners, kBaseline))
                bench.addPlanner(baseline);

            ProblemSummary summary{
                name, problem.startTime, problem.bestKnownArrival, problem.baselineArrival, problem.optimumKnown, {}};
            unsigned int runIndex = 0;

            bench.setPlannerSwitchEvent([&](const ob::PlannerPtr &planner) {
                runIndex = 0;
                summary.planners.push_back({planner->getName(), {}});
                // SimpleSetup::setup() would otherwise allocate (and set up) a default planner.
                ss.setPlanner(planner);
                if (planner->getName() == kBaseline)
                    problem.space->setTimeBounds(problem.startTime, problem.baselineArrival);
            });
            bench.setPreRunEvent([&](const ob::PlannerPtr &planner) {
                if (planner->getName() == kBaseline)
                    pdef->setGoal(makeFixedTimeGoal(problem, problem.baselineArrival));
                else
                {
                    // A fresh goal per run: a lazy sampler must start empty in every run.
                    pdef->setGoal(makeGoal(problem));
                    if (!planner->params().setParam("seed", std::to_string(o.seed + runIndex)))
                        throw std::runtime_error(planner->getName() + " has no 'seed' parameter");
                }
                ++runIndex;
            });
            bench.setPostRunEvent([&](const ob::PlannerPtr &planner, ompl::tools::Benchmark::RunProperties &run) {
                RunRecord r;
                // Within 10% of the best known travel time (durations, so that a start time of 100 s
                // does not make every arrival "close").
                const double target = problem.startTime + 1.1 * (problem.bestKnownArrival - problem.startTime);
                if (const auto *st = dynamic_cast<const STRRT *>(planner.get()))
                {
                    const auto &history = st->getSolutionHistory();
                    if (!history.empty())
                    {
                        r.firstTime = history.front().elapsed;
                        r.firstArrival = history.front().arrival;
                        r.finalArrival = history.back().arrival;
                        for (const auto &h : history)
                            if (h.arrival <= target)
                            {
                                r.within10 = h.elapsed;
                                break;
                            }
                    }
                }
                const og::PathGeometric *path = earliestExactSolution(*pdef);
                r.solved = path != nullptr;
                if (path != nullptr && !std::isfinite(r.firstArrival))
                {
                    // RRT returns at its first (and only) solution: the run time is its time to it.
                    r.firstTime = std::stod(run["time REAL"]);
                    r.firstArrival = r.finalArrival =
                        SpaceTimeStateSpace::getStateTime(path->getState(path->getStateCount() - 1));
                    if (r.finalArrival <= target)
                        r.within10 = r.firstTime;
                }
                if (path != nullptr)
                {
                    const double arrival = SpaceTimeStateSpace::getStateTime(path->getState(path->getStateCount() - 1));
                    if (std::abs(arrival - r.finalArrival) > 1e-9)
                        std::fprintf(stderr, "[%s/%s run %u] history arrival %.6f != best path arrival %.6f\n",
                                     name.c_str(), planner->getName().c_str(), runIndex - 1, r.finalArrival, arrival);
                    const PathCheck check = validatePath(problem, *path);
                    r.valid = check.valid;
                    if (!check.valid)
                        std::fprintf(stderr, "[%s/%s run %u] INVALID path (arrival %.6f): %s\n", name.c_str(),
                                     planner->getName().c_str(), runIndex - 1, arrival, check.reason.c_str());
                    run["valid BOOLEAN"] = r.valid ? "1" : "0";
                    const PathCheck finer = checkFiner(problem, *path, 100.0);
                    r.valid100 = finer.valid;
                    if (!finer.valid)
                        std::fprintf(stderr, "[%s/%s run %u] path rejected 100x finer (arrival %.6f): %s\n",
                                     name.c_str(), planner->getName().c_str(), runIndex - 1, arrival,
                                     finer.reason.c_str());
                    run["valid100x BOOLEAN"] = r.valid100 ? "1" : "0";
                }
                else
                {
                    run["valid BOOLEAN"] = "";
                    run["valid100x BOOLEAN"] = "";
                }
                run["time to first solution REAL"] = str(r.firstTime);
                run["first arrival REAL"] = str(r.firstArrival);
                run["final arrival REAL"] = str(r.finalArrival);
                // "%" would break ompl_benchmark_statistics (column names become SQL identifiers).
                run["time to within 10 percent REAL"] = str(r.within10);
                summary.planners.back().runs.push_back(r);
            });

            // No simplification: it would change the paths before postRunEvent sees them (and OMPL's
            // simplifier knows nothing about time). No console log file, no progress bar.
            ompl::tools::Benchmark::Request request(o.time, 4096.0, o.runs, 0.05, false, false, false);
            std::printf("%s: %u runs x %.2f s per planner ...\n", name.c_str(), o.runs, o.time);
            std::fflush(stdout);
            bench.benchmark(request);

            if (!o.out.empty())
            {
                const std::string file = (std::filesystem::path(o.out) / (name + ".log")).string();
                if (!bench.saveResultsToFile(file.c_str()))
                    throw std::runtime_error("cannot write " + file);
            }
            return summary;
        }

        std::string markdown(const std::vector<ProblemSummary> &all, const Options &o)
        {
            std::ostringstream md;
            md << "# ompl_st benchmark summary\n\n"
               << o.runs << " runs per planner, " << o.time << " s per run, base seed " << o.seed << ".\n"
               << "Medians are over solved runs; first/best is (first arrival - start time) / "
                  "(best known - start time), best known being the optimum where it is known (*) and the lower "
                  "bound or a measured value otherwise; % valid is over solved runs (independent validatePath, "
                  "1 ms / 1 mm); % valid 100x: the problem's own checker 100x finer than its motion validator "
                  "(checkFiner); within 10%: final travel time <= 1.1 x best known travel time.\n\n"
               << "| problem | planner | success % | median time to first [ms] | median first/best | "
                  "median final arrival [s] | best known [s] | within 10% | % valid | % valid 100x |\n"
               << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
            for (const ProblemSummary &p : all)
                for (const PlannerSummary &pl : p.planners)
                {
                    std::vector<double> firstTime, ratio, finalArrival;
                    unsigned int solved = 0, valid = 0, valid100 = 0, within = 0;
                    for (const RunRecord &r : pl.runs)
                    {
                        if (!r.solved)
                            continue;
                        ++solved;
                        valid += r.valid ? 1 : 0;
                        valid100 += r.valid100 ? 1 : 0;
                        within += std::isfinite(r.within10) ? 1 : 0;
                        firstTime.push_back(1e3 * r.firstTime);
                        ratio.push_back((r.firstArrival - p.startTime) / (p.bestKnown - p.startTime));
                        finalArrival.push_back(r.finalArrival);
                    }
                    const double n = static_cast<double>(pl.runs.size());
                    md << "| " << p.problem << " | " << pl.planner << " | " << cell(100.0 * solved / n, 0) << " | "
                       << cell(median(firstTime), 2) << " | " << cell(median(ratio), 3) << " | "
                       << cell(median(finalArrival), 3) << " | " << cell(p.bestKnown, 3) << (p.optimumKnown ? "*" : "")
                       << " | " << cell(100.0 * within / n, 0) << "% | "
                       << (solved > 0 ? cell(100.0 * valid / solved, 0) : std::string("-")) << " | "
                       << (solved > 0 ? cell(100.0 * valid100 / solved, 0) : std::string("-")) << " |\n";
                }
            md << "\nRRTfixedT is given the arrival time up front (the problem's baselineArrival: ";
            for (std::size_t i = 0; i < all.size(); ++i)
                md << (i ? ", " : "") << all[i].problem << " " << cell(all[i].baseline, 2);
            md << " s), so its arrival equals that guess.\n";
            return md.str();
        }
    }  // namespace
}  // namespace ompl_st::demo

int main(int argc, char **argv)
{
    using namespace ompl_st::demo;
    const Options o = parse(argc, argv);
    // Before anything creates an RNG: OMPL only honours the global seed before first use.
    ompl::RNG::setSeed(o.seed);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

    try
    {
        if (!o.out.empty())
            std::filesystem::create_directories(o.out);
        std::vector<ProblemSummary> all;
        for (const std::string &name : problemNames())
            if (wanted(o.problems, name))
                all.push_back(benchmarkProblem(name, o));

        const std::string md = markdown(all, o);
        std::printf("\n%s", md.c_str());
        if (!o.out.empty())
        {
            // Write to a temporary name, then rename: no partial summary on failure.
            const std::filesystem::path file = std::filesystem::path(o.out) / "summary.md";
            const std::filesystem::path tmp = std::filesystem::path(o.out) / "summary.md.tmp";
            {
                std::ofstream f(tmp);
                f << md;
                if (!f)
                    throw std::runtime_error("cannot write " + tmp.string());
            }
            std::filesystem::rename(tmp, file);
        }
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "ompl_st_benchmark: %s\n", e.what());
        return 2;
    }
    return 0;
}
