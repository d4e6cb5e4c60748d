// SPDX-License-Identifier: BSD-3-Clause
// The assembly benchmark of the paper's Sec. V (tracker issue 7): a sweep over scenario (the
// built-in scenes tower, wall, well, pavilion) x number of robots m x method (stamp's free switch
// times, the fixed-time-sampling baseline) x seed. Every run loads the scene with m robots, plans
// with its seed, and records the status, whether the plan passed the independent validator, the
// planner's metrics (Table I split) and a lower bound on the makespan.
//
// Outputs in --out DIR:
//   runs.csv (or runs.shard-I-of-N.csv with --shard)  one row per run, written as runs finish
//   <scenario>_m<m>.log  OMPL benchmark log per (scenario, m), one "planner" per method
//   summary.md           Table I (compute split) and Table II / Fig. 8 (makespan, speedup) in Markdown
//   assembly_<scenario>_*.png  plots by plot_assembly.py (when python3 with matplotlib is present)
//
//   assembly_benchmark [--scenarios a,b] [--robots 1,2] [--methods stamp,fixed-time] [--seeds N]
//                      [--seed-base N] [--time-limit S] [--period S] [--parts N] [--out DIR]
//                      [--quick | --scaling] [--shard I/N] [--no-plots]
//   assembly_benchmark merge [--out DIR] [--no-plots] [--recompute-bound] DIR...
//
// merge --recompute-bound recomputes every row's lower bound and ratio from its scene (scenario,
// m, parts) and its handover count, so recorded runs get the current bound without re-planning.
//
// The runs are planned one after the other in this process (one planner at a time, so each run
// has the machine's cores to itself as far as this program is concerned).
#include <stamp/tamp/Planner.h>
#include <stamp/tamp/SceneCheck.h>
#include <stamp/tools/PlannerFlags.h>

#include "AssemblyBenchmarkOptions.h"
#include "MakespanBound.h"

#include <ompl/util/Console.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef STAMP_BENCHMARK_SOURCE_DIR
#define STAMP_BENCHMARK_SOURCE_DIR "."
#endif

namespace
{
    namespace fs = std::filesystem;
    using namespace stamp::tamp;
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    constexpr double kInf = std::numeric_limits<double>::infinity();

    // ------------------------------------------------------------------ options

    using Options = stamp::benchmarks::AssemblyBenchmarkOptions;  // AssemblyBenchmarkOptions.h

    std::vector<int> paperRobots(const std::string &scenario)
    {
        if (scenario == "well")
            return {1, 5, 6};
        if (scenario == "pavilion")
            return {1, 5, 8};
        return {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    }

    /** The scaling sweep's robot counts: up to twice the paper's, where the paper's claim that the
        decomposition scales to many robots is put to the test. */
    std::vector<int> scalingRobots(const std::string &scenario)
    {
        if (scenario == "pavilion")
            return {5, 8, 12, 16};
        if (scenario == "tower")
            return {5, 10, 15};
        if (scenario == "wall")
            return {1, 5, 10, 15, 20};
        return paperRobots(scenario);
    }

    int paperSeeds(const std::string &scenario)
    {
        return scenario == "well" || scenario == "pavilion" ? 5 : 10;
    }

    // ------------------------------------------------------------------ lower bound

    using stamp::benchmarks::MakespanBound;

    /** A run's two bounds: the one that knows the assembly order (MakespanBound::value) and the
        one without it (MakespanBound::orderFree, the bound before issue 25). */
    struct RunBounds
    {
        double value{0.0};
        double orderFree{0.0};
    };

    RunBounds boundsOf(const MakespanBound &bound, std::size_t extraPhases)
    {
        return {bound.value(extraPhases), bound.orderFree(extraPhases)};
    }

    /** The bounds that hold for \a plan: with its number of extra part phases (handovers), and
        for its longest trajectory (the velocity slack the validator allows per point). */
    RunBounds boundFor(const Problem &problem, const MakespanBound &bound, const Plan &plan)
    {
        std::size_t longest = 0;
        for (const stamp::scene::Trajectory &t : plan.robotTrajectories)
            longest = std::max(longest, t.times.size());
        const std::size_t extra = stamp::benchmarks::extraPhases(plan);
        stamp::benchmarks::BoundOptions options;
        if (longest <= options.maxTrajectoryPoints)
            return boundsOf(bound, extra);
        options.maxTrajectoryPoints = longest;
        return boundsOf(stamp::benchmarks::makespanLowerBound(problem, options), extra);
    }

    // ------------------------------------------------------------------ runs

    struct RunRecord
    {
        std::string scenario;
        int parts{0};
        int robots{0};
        std::string method;
        std::uint64_t seed{0};
        std::string status;
        bool solved{false};
        bool validated{false};
        double total{kNaN}, keyframes{kNaN}, pathPlanning{kNaN}, postprocess{kNaN}, validation{kNaN};
        double cpu{kNaN};  ///< CPU time of the solve, all threads
        long threads{1};   ///< threads sharing the collision checks
        double makespan{kNaN}, lowerBound{kNaN}, ratio{kNaN}, busy{kNaN};
        double orderFreeBound{kNaN}, orderFreeRatio{kNaN};  ///< the bound without the assembly order
        long partsPlaced{0}, tasks{0}, handovers{0}, tried{0}, infeasible{0}, revisited{0}, backtracks{0};
        long keyframeSolves{0}, iterations{0};
        double timeLimit{0.0};
        std::string message;
    };

    /** The status enum of the logs: the planner's names, then "error" (the run threw). */
    const std::vector<std::string> kStatuses{toString(PlanStatus::Solved),      toString(PlanStatus::Infeasible),
                                             toString(PlanStatus::TimeLimit),   toString(PlanStatus::Cancelled),
                                             toString(PlanStatus::InvalidPlan), "error"};

    int statusIndex(const std::string &s)
    {
        for (std::size_t i = 0; i < kStatuses.size(); ++i)
            if (kStatuses[i] == s)
                return static_cast<int>(i);
        return static_cast<int>(kStatuses.size() - 1);
    }

    const char *const kCsvHeader =
        "scenario,parts,robots,method,seed,status,solved,validated,total_s,cpu_s,threads,keyframes_s,"
        "path_planning_s,postprocess_s,validation_s,makespan_s,lower_bound_s,makespan_ratio,order_free_bound_s,"
        "order_free_ratio,busy_mean,parts_placed,tasks,handovers,subproblems_tried,subproblems_infeasible,"
        "subproblems_revisited,backtracks,keyframe_solves,planner_iterations,time_limit_s,message";
    /** The header before the collision checks were shared among threads (no cpu_s, threads:
        one thread, CPU time not recorded). */
    const char *const kCsvHeaderOneThread =
        "scenario,parts,robots,method,seed,status,solved,validated,total_s,keyframes_s,path_planning_s,"
        "postprocess_s,validation_s,makespan_s,lower_bound_s,makespan_ratio,order_free_bound_s,order_free_ratio,"
        "busy_mean,parts_placed,tasks,handovers,subproblems_tried,subproblems_infeasible,subproblems_revisited,"
        "backtracks,keyframe_solves,planner_iterations,time_limit_s,message";
    /** The header before issue 25 (no order-free columns: its lower_bound_s was order-free). */
    const char *const kCsvHeaderOrderFree =
        "scenario,parts,robots,method,seed,status,solved,validated,total_s,keyframes_s,path_planning_s,"
        "postprocess_s,validation_s,makespan_s,lower_bound_s,makespan_ratio,busy_mean,parts_placed,tasks,"
        "handovers,subproblems_tried,subproblems_infeasible,subproblems_revisited,backtracks,keyframe_solves,"
        "planner_iterations,time_limit_s,message";

    std::string num(double v, int digits = 4)
    {
        if (!std::isfinite(v))
            return "nan";
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.*f", digits, v);
        return buf;
    }

    std::string csvQuote(const std::string &s)
    {
        std::string out = "\"";
        for (const char c : s)
        {
            if (c == '"')
                out += "\"\"";
            else if (c == '\n' || c == '\r')
                out += ' ';
            else
                out += c;
        }
        return out + "\"";
    }

    std::string csvRow(const RunRecord &r)
    {
        std::ostringstream o;
        o << r.scenario << ',' << r.parts << ',' << r.robots << ',' << r.method << ',' << r.seed << ',' << r.status
          << ',' << (r.solved ? 1 : 0) << ',' << (r.validated ? 1 : 0) << ',' << num(r.total) << ',' << num(r.cpu)
          << ',' << r.threads << ',' << num(r.keyframes) << ',' << num(r.pathPlanning) << ',' << num(r.postprocess)
          << ',' << num(r.validation) << ',' << num(r.makespan) << ',' << num(r.lowerBound) << ',' << num(r.ratio)
          << ',' << num(r.orderFreeBound) << ',' << num(r.orderFreeRatio) << ',' << num(r.busy) << ',' << r.partsPlaced
          << ',' << r.tasks << ',' << r.handovers << ',' << r.tried << ',' << r.infeasible << ',' << r.revisited << ','
          << r.backtracks << ',' << r.keyframeSolves << ',' << r.iterations << ',' << num(r.timeLimit, 1) << ','
          << csvQuote(r.message);
        return o.str();
    }

    std::vector<std::string> csvFields(const std::string &line)
    {
        std::vector<std::string> fields(1);
        bool quoted = false;
        for (std::size_t i = 0; i < line.size(); ++i)
        {
            const char c = line[i];
            if (quoted)
            {
                if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
                {
                    fields.back() += '"';
                    ++i;
                }
                else if (c == '"')
                    quoted = false;
                else
                    fields.back() += c;
            }
            else if (c == '"')
                quoted = true;
            else if (c == ',')
                fields.emplace_back();
            else
                fields.back() += c;
        }
        return fields;
    }

    /** A CSV number; an empty field or "nan" is a value the run did not produce (an unsolved
        run has no makespan, a run without a plan no ratio), read back as NaN. */
    double toDouble(const std::string &s)
    {
        if (s.empty() || s == "nan")
            return kNaN;
        return std::stod(s);
    }

    std::vector<RunRecord> readCsv(const fs::path &file)
    {
        std::ifstream in(file);
        if (!in)
            throw std::runtime_error(file.string() + ": cannot open");
        std::string line;
        if (!std::getline(in, line) ||
            (line != kCsvHeader && line != kCsvHeaderOneThread && line != kCsvHeaderOrderFree))
            throw std::runtime_error(file.string() + ": not a runs CSV of this version (header differs)");
        // Files written before the order-free columns: their bound is the order-free one. Fields
        // are found by their column names, so both layouts read with the same code.
        const bool orderFreeOnly = line == kCsvHeaderOrderFree;
        const bool withThreads = line == kCsvHeader;
        const std::vector<std::string> columns = csvFields(line);
        const auto column = [&columns, &file](const std::string &name) {
            const auto it = std::find(columns.begin(), columns.end(), name);
            if (it == columns.end())
                throw std::runtime_error(file.string() + ": no column '" + name + "' in the header");
            return static_cast<std::size_t>(it - columns.begin());
        };
        std::vector<RunRecord> runs;
        int lineNo = 1;
        while (std::getline(in, line))
        {
            ++lineNo;
            if (line.empty())
                continue;
            const std::vector<std::string> f = csvFields(line);
            if (f.size() != columns.size())
                throw std::runtime_error(file.string() + ":" + std::to_string(lineNo) + ": expected " +
                                         std::to_string(columns.size()) + " fields");
            const auto text = [&](const char *name) -> const std::string & { return f[column(name)]; };
            const auto number = [&](const char *name) { return toDouble(text(name)); };
            const auto count = [&](const char *name) { return std::stol(text(name)); };
            RunRecord r;
            try
            {
                r.scenario = text("scenario");
                r.parts = std::stoi(text("parts"));
                r.robots = std::stoi(text("robots"));
                r.method = text("method");
                r.seed = std::stoull(text("seed"));
                r.status = text("status");
                r.solved = text("solved") == "1";
                r.validated = text("validated") == "1";
                r.total = number("total_s");
                r.cpu = withThreads ? number("cpu_s") : kNaN;
                r.threads = withThreads ? count("threads") : 1;
                r.keyframes = number("keyframes_s");
                r.pathPlanning = number("path_planning_s");
                r.postprocess = number("postprocess_s");
                r.validation = number("validation_s");
                r.makespan = number("makespan_s");
                r.lowerBound = number("lower_bound_s");
                r.ratio = number("makespan_ratio");
                r.orderFreeBound = orderFreeOnly ? r.lowerBound : number("order_free_bound_s");
                r.orderFreeRatio = orderFreeOnly ? r.ratio : number("order_free_ratio");
                r.busy = number("busy_mean");
                r.partsPlaced = count("parts_placed");
                r.tasks = count("tasks");
                r.handovers = count("handovers");
                r.tried = count("subproblems_tried");
                r.infeasible = count("subproblems_infeasible");
                r.revisited = count("subproblems_revisited");
                r.backtracks = count("backtracks");
                r.keyframeSolves = count("keyframe_solves");
                r.iterations = count("planner_iterations");
                r.timeLimit = number("time_limit_s");
                r.message = text("message");
            }
            catch (const std::logic_error &)
            {
                // std::stoi / stod on a field that is not a number: say where.
                throw std::runtime_error(file.string() + ":" + std::to_string(lineNo) +
                                         ": a numeric field is not a number");
            }
            runs.push_back(r);
        }
        return runs;
    }

    struct Config
    {
        std::string scenario;
        int robots{0};
        std::uint64_t seed{0};
        std::string method;
    };

    /** All configurations in a fixed order (scenario, m, seed, method), so --shard I/N picks the
        same runs on every machine; the methods alternate, so a slice holds both of them. */
    std::vector<Config> configurations(const Options &o)
    {
        std::vector<Config> all;
        for (const std::string &s : o.scenarios)
        {
            const std::vector<int> ms = !o.robots.empty() ? o.robots : o.scaling ? scalingRobots(s) : paperRobots(s);
            const int seeds = o.seeds > 0 ? o.seeds : paperSeeds(s);
            for (const int m : ms)
                for (int k = 0; k < seeds; ++k)
                    for (const std::string &method : o.methods)
                        all.push_back({s, m, o.seedBase + static_cast<std::uint64_t>(k), method});
        }
        return all;
    }

    RunRecord runOne(const Config &c, const Options &o, const Problem &problem, const MakespanBound &bound)
    {
        RunRecord r;
        r.scenario = c.scenario;
        r.parts = static_cast<int>(problem.building.parts.size());
        r.robots = c.robots;
        r.method = c.method;
        r.seed = c.seed;
        r.timeLimit = o.planner.budgets.timeLimit;
        PlannerOptions options = o.planner;
        options.seed = c.seed;
        options.timing = c.method == "stamp" ? SwitchTiming::Free : SwitchTiming::FixedPeriod;
        try
        {
            const PlanResult result = plan(problem, options);
            const PlanMetrics &mt = result.plan.metrics;
            r.status = toString(result.status);
            r.solved = result.solved();
            r.validated = result.solved() && result.validation.ok;
            r.total = mt.totalSeconds;
            r.cpu = mt.cpuSeconds;
            r.threads = static_cast<long>(mt.threads);
            r.keyframes = mt.keyframeSeconds;
            r.pathPlanning = mt.pathPlanningSeconds;
            r.postprocess = mt.postprocessSeconds;
            r.validation = mt.validationSeconds;
            r.partsPlaced = static_cast<long>(result.plan.placementOrder.size());
            r.tasks = static_cast<long>(result.plan.tasks.size());
            for (const TaskRecord &t : result.plan.tasks)
                if (t.kind == stamp::keyframes::TaskKind::HandoverTake)
                    ++r.handovers;
            r.tried = mt.subproblemsTried;
            r.infeasible = mt.subproblemsInfeasible;
            r.revisited = mt.subproblemsRevisited;
            r.backtracks = mt.backtracks;
            r.keyframeSolves = mt.keyframeSolves;
            r.iterations = mt.plannerIterations;
            if (!mt.busyFraction.empty())
            {
                double sum = 0.0;
                for (const double b : mt.busyFraction)
                    sum += b;
                r.busy = sum / static_cast<double>(mt.busyFraction.size());
            }
            const RunBounds bounds = boundFor(problem, bound, result.plan);
            r.lowerBound = bounds.value;
            r.orderFreeBound = bounds.orderFree;
            if (r.solved)
            {
                r.makespan = mt.makespan;
                if (r.lowerBound > 0.0)
                    r.ratio = r.makespan / r.lowerBound;
                if (r.orderFreeBound > 0.0)
                    r.orderFreeRatio = r.makespan / r.orderFreeBound;
            }
            r.message = result.message;
            if (result.solved() && !result.validation.ok)
                r.message += " | " + result.validation.summary();
        }
        catch (const std::exception &e)
        {
            r.status = "error";
            r.message = e.what();
        }
        return r;
    }

    // ------------------------------------------------------------------ statistics and outputs

    /** Percentile by linear interpolation between order statistics (numpy's default). */
    double percentile(std::vector<double> v, double p)
    {
        v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
        if (v.empty())
            return kNaN;
        std::sort(v.begin(), v.end());
        const double pos = p * static_cast<double>(v.size() - 1);
        const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
        const std::size_t hi = std::min(lo + 1, v.size() - 1);
        return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
    }

    std::string medianCell(const std::vector<double> &v, int digits = 2)
    {
        const double med = percentile(v, 0.5);
        if (!std::isfinite(med))
            return "–";
        return num(med, digits) + " [" + num(percentile(v, 0.25), digits) + ", " + num(percentile(v, 0.75), digits) +
               "]";
    }

    using Group = std::vector<const RunRecord *>;
    /** stamp before the baseline, as in the paper's tables. */
    struct MethodLess
    {
        bool operator()(const std::string &a, const std::string &b) const
        {
            return std::make_pair(a != "stamp", a) < std::make_pair(b != "stamp", b);
        }
    };
    using MethodGroups = std::map<std::string, Group, MethodLess>;
    /** (scenario, m) -> method -> runs, scenarios in the paper's order. */
    using Grouped = std::map<std::pair<int, int>, MethodGroups>;

    int scenarioOrder(const std::string &s)
    {
        static const std::vector<std::string> order{"tower", "wall", "well", "pavilion"};
        const auto it = std::find(order.begin(), order.end(), s);
        return it == order.end() ? 100 : static_cast<int>(it - order.begin());
    }

    struct Grouping
    {
        std::vector<std::string> scenarioNames;  // index -> name
        Grouped groups;
    };

    Grouping group(const std::vector<RunRecord> &runs)
    {
        Grouping g;
        std::vector<std::string> names;
        for (const RunRecord &r : runs)
            if (std::find(names.begin(), names.end(), r.scenario) == names.end())
                names.push_back(r.scenario);
        std::stable_sort(names.begin(), names.end(), [](const std::string &a, const std::string &b) {
            return scenarioOrder(a) < scenarioOrder(b);
        });
        g.scenarioNames = names;
        for (const RunRecord &r : runs)
        {
            const int s = static_cast<int>(std::find(names.begin(), names.end(), r.scenario) - names.begin());
            g.groups[{s, r.robots}][r.method].push_back(&r);
        }
        return g;
    }

    template <typename F>
    std::vector<double> solvedValues(const Group &runs, F f)
    {
        std::vector<double> v;
        for (const RunRecord *r : runs)
            if (r->solved)
                v.push_back(f(*r));
        return v;
    }

    std::string hostName()
    {
        char buf[256] = {0};
        if (::gethostname(buf, sizeof buf - 1) != 0)
            return "unknown";
        return buf;
    }

    std::string cpuInfo()
    {
        std::ifstream in("/proc/cpuinfo");
        std::string line, model;
        int cores = 0;
        while (std::getline(in, line))
        {
            if (line.rfind("model name", 0) == 0 && model.empty())
                model = line.substr(line.find(':') + 2);
            if (line.rfind("processor", 0) == 0)
                ++cores;
        }
        return (model.empty() ? std::string("unknown CPU") : model) + ", " + std::to_string(cores) + " logical cores";
    }

    std::string nowString()
    {
        const std::time_t t = std::time(nullptr);
        char buf[64];
        std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", std::localtime(&t));
        return buf;
    }

    void writeAtomically(const fs::path &file, const std::string &content)
    {
        const fs::path tmp = file.string() + ".tmp";
        {
            std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
            f << content;
            f.close();
            if (!f)
                throw std::runtime_error("cannot write " + tmp.string());
        }
        fs::rename(tmp, file);
    }

    /** One OMPL benchmark log (the format ompl_benchmark_statistics reads) per (scenario, m). */
    std::string omplLog(const std::string &scenario, int m, const MethodGroups &methods)
    {
        const RunRecord &any = *methods.begin()->second.front();
        std::size_t maxRuns = 0;
        double totalTime = 0.0;
        std::uint64_t minSeed = std::numeric_limits<std::uint64_t>::max();
        for (const auto &[name, runs] : methods)
        {
            maxRuns = std::max(maxRuns, runs.size());
            for (const RunRecord *r : runs)
            {
                if (std::isfinite(r->total))
                    totalTime += r->total;
                minSeed = std::min(minSeed, r->seed);
            }
        }
        std::ostringstream o;
        o << "stamp version 0.1\n";
        o << "Experiment assembly_" << scenario << "_m" << m << "\n";
        o << "3 experiment properties\n";
        o << "scenario VARCHAR(128) = " << scenario << "\n";
        o << "parts INTEGER = " << any.parts << "\n";
        o << "robots INTEGER = " << m << "\n";
        o << "Running on " << hostName() << "\n";
        o << "Starting at " << nowString() << "\n";
        o << "<<<|\nassembly_benchmark: built-in scene '" << scenario << "' with " << m << " robots, " << any.parts
          << " parts; one planner per method (stamp: free switch times; fixed-time: switches at multiples of the "
             "period); run k uses seed base + k\n|>>>\n";
        o << "<<<|\n" << cpuInfo() << "\n|>>>\n";
        o << (minSeed == std::numeric_limits<std::uint64_t>::max() ? 0 : minSeed) << " is the random seed\n";
        o << any.timeLimit << " seconds per run\n";
        o << "0 MB per run\n";
        o << maxRuns << " runs per planner\n";
        o << totalTime << " seconds spent to collect the data\n";
        o << "1 enum type\n";
        o << "status";
        for (const std::string &s : kStatuses)
            o << '|' << s;
        o << "\n";
        o << methods.size() << " planners\n";
        for (const auto &[name, runs] : methods)
        {
            o << name << "\n";
            o << "1 common properties\n";
            o << "timing = " << (name == "stamp" ? "free" : "fixed period") << "\n";
            // Names become SQL columns: letters, digits and spaces only.
            o << "23 properties for each run\n"
                 "time REAL\n"
                 "keyframes time REAL\n"
                 "path planning time REAL\n"
                 "postprocessing time REAL\n"
                 "validation time REAL\n"
                 "makespan REAL\n"
                 "lower bound REAL\n"
                 "makespan ratio REAL\n"
                 "solved BOOLEAN\n"
                 "validated BOOLEAN\n"
                 "status ENUM\n"
                 "seed INTEGER\n"
                 "parts placed INTEGER\n"
                 "tasks INTEGER\n"
                 "handovers INTEGER\n"
                 "subproblems tried INTEGER\n"
                 "subproblems infeasible INTEGER\n"
                 "subproblems revisited INTEGER\n"
                 "backtracks INTEGER\n"
                 "keyframe solves INTEGER\n"
                 "planner iterations INTEGER\n"
                 "busy fraction REAL\n"
                 "time limit REAL\n";
            o << runs.size() << " runs\n";
            for (const RunRecord *r : runs)
            {
                o << num(r->total) << "; " << num(r->keyframes) << "; " << num(r->pathPlanning) << "; "
                  << num(r->postprocess) << "; " << num(r->validation) << "; " << num(r->makespan) << "; "
                  << num(r->lowerBound) << "; " << num(r->ratio) << "; " << (r->solved ? 1 : 0) << "; "
                  << (r->validated ? 1 : 0) << "; " << statusIndex(r->status) << "; " << r->seed << "; "
                  << r->partsPlaced << "; " << r->tasks << "; " << r->handovers << "; " << r->tried << "; "
                  << r->infeasible << "; " << r->revisited << "; " << r->backtracks << "; " << r->keyframeSolves << "; "
                  << r->iterations << "; " << num(r->busy) << "; " << num(r->timeLimit, 1) << "; \n";
            }
            o << ".\n";
        }
        return o.str();
    }

    std::string summaryMarkdown(const std::vector<RunRecord> &runs, const std::string &command, double wallSeconds)
    {
        const Grouping g = group(runs);
        std::ostringstream o;
        o << "# Assembly benchmark (paper Sec. V, Tables I and II)\n\n";
        o << "Host: " << hostName() << ", " << cpuInfo() << ". Written " << nowString() << " by `" << command << "`";
        if (wallSeconds > 0.0)
            o << " in " << num(wallSeconds / 60.0, 1) << " min of wall time";
        double planned = 0.0;
        for (const RunRecord &r : runs)
            if (std::isfinite(r.total))
                planned += r.total;
        // One run at a time per process; a merge of shards does not know whether they ran side
        // by side (on a shared machine their timings are then inflated alike).
        o << ". " << runs.size() << " runs, one at a time per process (shards may have run side by side), "
          << num(planned / 60.0, 1) << " min of planning in total (sum of the runs' wall clocks).\n\n";
        o << "Times are medians [25th, 75th percentile] in seconds over the **solved** runs of each cell; "
             "`solved` counts runs that ended Solved (every part placed, validator passed), `valid` the runs "
             "whose plan passed the independent validator. Unsolved runs are listed at the end.\n\n";

        o << "## Table I: computation time\n\n";
        o << "| scenario | parts | m | method | solved | valid | keyframes | path planning | post-processing | "
             "validation | total |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
        for (const auto &[key, methods] : g.groups)
            for (const auto &[method, group] : methods)
            {
                int solved = 0, valid = 0;
                for (const RunRecord *r : group)
                {
                    solved += r->solved ? 1 : 0;
                    valid += r->validated ? 1 : 0;
                }
                o << "| " << g.scenarioNames[static_cast<std::size_t>(key.first)] << " | " << group.front()->parts
                  << " | " << key.second << " | " << method << " | " << solved << "/" << group.size() << " | " << valid
                  << "/" << group.size() << " | "
                  << medianCell(solvedValues(group, [](const RunRecord &r) { return r.keyframes; })) << " | "
                  << medianCell(solvedValues(group, [](const RunRecord &r) { return r.pathPlanning; })) << " | "
                  << medianCell(solvedValues(group, [](const RunRecord &r) { return r.postprocess; })) << " | "
                  << medianCell(solvedValues(group, [](const RunRecord &r) { return r.validation; })) << " | "
                  << medianCell(solvedValues(group, [](const RunRecord &r) { return r.total; })) << " |\n";
            }

        o << "\n## Relative computation time (Fig. 9 / 11)\n\n";
        o << "Share of the summed total over the solved runs of a cell; `other` is the rest of the wall clock "
             "(search bookkeeping, scene and collision-world updates, problem setup).\n\n";
        o << "| scenario | m | method | keyframes | path planning | post-processing | validation | other |\n"
             "|---|---|---|---|---|---|---|---|\n";
        for (const auto &[key, methods] : g.groups)
            for (const auto &[method, group] : methods)
            {
                double k = 0, p = 0, q = 0, v = 0, t = 0;
                for (const RunRecord *r : group)
                    if (r->solved)
                    {
                        k += r->keyframes;
                        p += r->pathPlanning;
                        q += r->postprocess;
                        v += r->validation;
                        t += r->total;
                    }
                auto pct = [&](double x) { return t > 0.0 ? num(100.0 * x / t, 1) + " %" : std::string("–"); };
                o << "| " << g.scenarioNames[static_cast<std::size_t>(key.first)] << " | " << key.second << " | "
                  << method << " | " << pct(k) << " | " << pct(p) << " | " << pct(q) << " | " << pct(v) << " | "
                  << pct(t - k - p - q - v) << " |\n";
            }

        o << "\n## Table II / Fig. 8: makespan (execution time)\n\n";
        o << "Makespan in seconds of the solved runs; speedup = median fixed-time makespan / median stamp "
             "makespan; bound = the lower bound of benchmarks/README.md, assembly order included (all runs of the "
             "cell), ratio = makespan / bound per solved run; order-free bound = the same without the assembly "
             "order (the bound before issue 25).\n\n";
        o << "| scenario | m | stamp makespan | fixed-time makespan | speedup | bound | order-free bound | stamp ratio | "
             "fixed-time ratio |\n|---|---|---|---|---|---|---|---|---|\n";
        for (const auto &[key, methods] : g.groups)
        {
            static const Group none;
            const auto find = [&](const std::string &m) -> const Group & {
                const auto it = methods.find(m);
                return it == methods.end() ? none : it->second;
            };
            const Group &st = find("stamp");
            const Group &ft = find("fixed-time");
            const auto makespan = [](const RunRecord &r) { return r.makespan; };
            const auto ratio = [](const RunRecord &r) { return r.ratio; };
            // The bound belongs to the problem (and the handover case), not to a solved plan.
            std::vector<double> bounds, orderFree;
            for (const auto &[method, group] : methods)
                for (const RunRecord *r : group)
                {
                    bounds.push_back(r->lowerBound);
                    orderFree.push_back(r->orderFreeBound);
                }
            const double ms = percentile(solvedValues(st, makespan), 0.5);
            const double mf = percentile(solvedValues(ft, makespan), 0.5);
            o << "| " << g.scenarioNames[static_cast<std::size_t>(key.first)] << " | " << key.second << " | "
              << medianCell(solvedValues(st, makespan), 1) << " | " << medianCell(solvedValues(ft, makespan), 1)
              << " | " << (std::isfinite(ms) && std::isfinite(mf) && ms > 0 ? num(mf / ms, 2) + "×" : "–") << " | "
              << medianCell(bounds, 1) << " | " << medianCell(orderFree, 1) << " | "
              << medianCell(solvedValues(st, ratio), 1) << " | " << medianCell(solvedValues(ft, ratio), 1) << " |\n";
        }

        o << "\n## Unsolved or invalid runs\n\n";
        int failures = 0;
        for (const RunRecord &r : runs)
            if (!r.solved || !r.validated)
            {
                if (failures++ == 0)
                    o << "| scenario | m | method | seed | status | parts placed | total (s) | message |\n"
                         "|---|---|---|---|---|---|---|---|\n";
                std::string msg = r.message;
                std::replace(msg.begin(), msg.end(), '|', '/');
                if (msg.size() > 200)
                    msg = msg.substr(0, 197) + "...";
                o << "| " << r.scenario << " | " << r.robots << " | " << r.method << " | " << r.seed << " | "
                  << r.status << " | " << r.partsPlaced << "/" << r.parts << " | " << num(r.total, 1) << " | " << msg
                  << " |\n";
            }
        if (failures == 0)
            o << "None: every run was solved and validated.\n";
        return o.str();
    }

    /** The first python3 that has matplotlib: the one on PATH, else Debian's (a pyenv or venv
        python3 on PATH often lacks the Debian package python3-matplotlib). Empty when none. */
    std::string pythonWithMatplotlib()
    {
        for (const char *python : {"python3", "/usr/bin/python3"})
            if (std::system((std::string(python) + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) == 0)
                return python;
        return {};
    }

    std::string shellQuote(const std::string &s)
    {
        std::string out = "'";
        for (const char c : s)
            out += c == '\'' ? std::string("'\\''") : std::string(1, c);
        return out + "'";
    }

    /** Logs, summary.md and plots from all runs. */
    void writeReports(const std::vector<RunRecord> &runs, const Options &o, const std::string &command,
                      double wallSeconds)
    {
        const fs::path out(o.out);
        const Grouping g = group(runs);
        for (const auto &[key, methods] : g.groups)
        {
            const std::string scenario = g.scenarioNames[static_cast<std::size_t>(key.first)];
            writeAtomically(out / (scenario + "_m" + std::to_string(key.second) + ".log"),
                            omplLog(scenario, key.second, methods));
        }
        const std::string md = summaryMarkdown(runs, command, wallSeconds);
        writeAtomically(out / "summary.md", md);
        std::printf("\n%s\n", md.c_str());
        if (!o.plots)
            return;
        const std::string script = std::string(STAMP_BENCHMARK_SOURCE_DIR) + "/plot_assembly.py";
        const std::string python = pythonWithMatplotlib();
        if (!fs::exists(script) || python.empty())
        {
            std::fprintf(stderr, "assembly_benchmark: plots skipped (needs python3 with matplotlib and %s)\n",
                         script.c_str());
            return;
        }
        const std::string cmd = python + " " + shellQuote(script) + " " + shellQuote((out / "runs.csv").string()) +
                                " " + shellQuote(out.string());
        if (std::system(cmd.c_str()) != 0)
            std::fprintf(stderr, "assembly_benchmark: plot_assembly.py failed (the tables and logs are written)\n");
    }

    std::string joinArgs(int argc, char **argv)
    {
        std::string s = "assembly_benchmark";
        for (int i = 1; i < argc; ++i)
            s += std::string(" ") + argv[i];
        return s;
    }

    void writeCsv(const fs::path &file, const std::vector<RunRecord> &runs)
    {
        std::string content = std::string(kCsvHeader) + "\n";
        for (const RunRecord &r : runs)
            content += csvRow(r) + "\n";
        writeAtomically(file, content);
    }

    /** Every run's bound and ratio from its scene, as the sweep would compute them now. The CSV
        keeps the handover count, not the plan: for tamp's plans the extra part phases are the
        handovers (a part is never put down between its pick and its place). */
    void recomputeBounds(std::vector<RunRecord> &runs)
    {
        std::map<std::tuple<std::string, int, int>, MakespanBound> bounds;
        for (RunRecord &r : runs)
        {
            if (r.parts <= 0)
                continue;  // the scene did not load for this run: no problem, no bound
            const auto key = std::make_tuple(r.scenario, r.robots, r.parts);
            auto it = bounds.find(key);
            if (it == bounds.end())
            {
                SceneOverrides overrides;
                overrides.robots = r.robots;
                Problem p = loadSceneFile(resolveScenePath(r.scenario), overrides);
                if (static_cast<int>(p.building.parts.size()) != r.parts)
                {
                    overrides.parts = r.parts;
                    p = loadSceneFile(resolveScenePath(r.scenario), overrides);
                }
                if (static_cast<int>(p.building.parts.size()) != r.parts)
                    throw std::runtime_error("--recompute-bound: scene '" + r.scenario + "' has " +
                                             std::to_string(p.building.parts.size()) + " parts, the run " +
                                             std::to_string(r.parts));
                it = bounds.emplace(key, stamp::benchmarks::makespanLowerBound(p)).first;
            }
            const RunBounds b = boundsOf(it->second, static_cast<std::size_t>(std::max(0L, r.handovers)));
            const bool has = r.solved && std::isfinite(r.makespan);
            r.lowerBound = b.value;
            r.ratio = has && b.value > 0.0 ? r.makespan / b.value : kNaN;
            r.orderFreeBound = b.orderFree;
            r.orderFreeRatio = has && b.orderFree > 0.0 ? r.makespan / b.orderFree : kNaN;
        }
    }

    int runMerge(const Options &o, const std::string &command)
    {
        // Later files win for a repeated (scenario, m, method, seed, parts), so a re-run shard
        // replaces the earlier one.
        std::map<std::tuple<std::string, int, std::string, std::uint64_t, int>, RunRecord> byKey;
        for (const std::string &dir : o.mergeDirs)
        {
            std::vector<fs::path> files;
            for (const auto &entry : fs::directory_iterator(dir))
            {
                const std::string name = entry.path().filename().string();
                if (name.rfind("runs", 0) == 0 && entry.path().extension() == ".csv")
                    files.push_back(entry.path());
            }
            std::sort(files.begin(), files.end());
            for (const fs::path &f : files)
                for (RunRecord &r : readCsv(f))
                    byKey[{r.scenario, r.robots, r.method, r.seed, r.parts}] = r;
        }
        std::vector<RunRecord> runs;
        for (auto &[key, r] : byKey)
            runs.push_back(r);
        std::stable_sort(runs.begin(), runs.end(), [](const RunRecord &a, const RunRecord &b) {
            return std::make_tuple(scenarioOrder(a.scenario), a.scenario, a.robots, a.seed, a.method) <
                   std::make_tuple(scenarioOrder(b.scenario), b.scenario, b.robots, b.seed, b.method);
        });
        if (runs.empty())
            throw std::runtime_error("merge: no runs*.csv with runs found");
        if (o.recomputeBound)
            recomputeBounds(runs);
        fs::create_directories(o.out);
        writeCsv(fs::path(o.out) / "runs.csv", runs);
        writeReports(runs, o, command, 0.0);
        std::fprintf(stderr, "merged %zu runs into %s\n", runs.size(), o.out.c_str());
        return 0;
    }

    int runSweep(const Options &o, const std::string &command)
    {
        const auto t0 = std::chrono::steady_clock::now();
        const std::vector<Config> all = configurations(o);
        std::vector<Config> mine;
        for (std::size_t i = static_cast<std::size_t>(o.shardIndex); i < all.size();
             i += static_cast<std::size_t>(o.shardCount))
            mine.push_back(all[i]);
        fs::create_directories(o.out);
        const bool sharded = o.shardCount > 1;
        const fs::path csv = fs::path(o.out) / (sharded ? "runs.shard-" + std::to_string(o.shardIndex) + "-of-" +
                                                              std::to_string(o.shardCount) + ".csv"
                                                        : std::string("runs.csv"));
        std::fprintf(stderr, "assembly_benchmark: %zu of %zu runs, time limit %.0f s each, rows to %s\n", mine.size(),
                     all.size(), o.planner.budgets.timeLimit, csv.string().c_str());

        // Problems and their bounds are the same for every seed and method.
        std::map<std::pair<std::string, int>, std::pair<Problem, MakespanBound>> problems;
        std::vector<RunRecord> runs;
        std::ofstream rows(csv, std::ios::trunc);
        rows << kCsvHeader << "\n" << std::flush;
        for (std::size_t i = 0; i < mine.size(); ++i)
        {
            const Config &c = mine[i];
            const auto key = std::make_pair(c.scenario, c.robots);
            RunRecord r;
            try
            {
                auto it = problems.find(key);
                if (it == problems.end())
                {
                    SceneOverrides overrides;
                    overrides.robots = c.robots;
                    if (o.parts > 0)
                        overrides.parts = o.parts;
                    Problem p = loadSceneFile(resolveScenePath(c.scenario), overrides);
                    const MakespanBound b = stamp::benchmarks::makespanLowerBound(p);
                    std::fprintf(stderr,
                                 "%s m=%d: %zu parts; makespan bound %.2f s: one part %.2f s, (carries + empty "
                                 "trips) / %zu carriers %.2f s, support chains %.2f s; with handovers %.2f s (tool "
                                 "speed <= %.2f m/s)\n",
                                 c.scenario.c_str(), c.robots, p.building.parts.size(), b.value(0), b.single,
                                 b.carriers, b.workShare, b.chain, b.value(1), b.toolSpeed);
                    it = problems.emplace(key, std::make_pair(std::move(p), b)).first;
                }
                r = runOne(c, o, it->second.first, it->second.second);
            }
            catch (const std::exception &e)
            {
                // A scene that cannot be loaded with m robots is a failed run, not a crash of the sweep.
                r.scenario = c.scenario;
                r.robots = c.robots;
                r.method = c.method;
                r.seed = c.seed;
                r.timeLimit = o.planner.budgets.timeLimit;
                r.status = "error";
                r.message = e.what();
            }
            std::fprintf(stderr, "[%zu/%zu] %s m=%d %s seed %llu: %s%s, total %.1f s, makespan %s s (bound %s)%s%s\n",
                         i + 1, mine.size(), c.scenario.c_str(), c.robots, c.method.c_str(),
                         static_cast<unsigned long long>(c.seed), r.status.c_str(),
                         r.solved ? (r.validated ? ", valid" : ", INVALID") : "", r.total, num(r.makespan, 1).c_str(),
                         num(r.lowerBound, 1).c_str(), r.solved ? "" : ": ", r.solved ? "" : r.message.c_str());
            rows << csvRow(r) << "\n" << std::flush;
            runs.push_back(r);
        }
        rows.close();
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::fprintf(stderr, "assembly_benchmark: %zu runs in %.1f s\n", runs.size(), wall);
        if (sharded)
        {
            std::fprintf(stderr,
                         "shard written; combine the shards with: assembly_benchmark merge --out DIR DIR1 DIR2 ...\n");
            return 0;
        }
        writeReports(runs, o, command, wall);
        return 0;
    }
}  // namespace

int main(int argc, char **argv)
{
    Options o;
    try
    {
        o = stamp::benchmarks::parseAssemblyBenchmarkArguments(argc, argv);
    }
    catch (const stamp::benchmarks::HelpRequested &help)
    {
        std::fputs(help.text.c_str(), stdout);
        return 0;
    }
    catch (const stamp::tools::CommandLineError &e)
    {
        std::fprintf(stderr, "assembly_benchmark: error: %s (see assembly_benchmark --help)\n", e.what());
        return 2;
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const std::string command = joinArgs(argc, argv);
    try
    {
        return o.merge ? runMerge(o, command) : runSweep(o, command);
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "assembly_benchmark: %s\n", e.what());
        return 2;
    }
}
