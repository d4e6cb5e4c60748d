// SPDX-License-Identifier: BSD-3-Clause
// The `stamp` command: plans a scene (built-in or a scene file) and writes the outputs, re-checks
// a plan file with the independent validator, lists the built-in scenes, checks a robot model.
//
// Exit codes: 0 a validated plan / a valid plan file; 1 no plan (infeasible, time limit, cancelled,
// rejected by the validator) / an invalid plan file; 2 bad input (scene file, options, unreadable
// plan file, output directory). Messages go to stderr, one line for an input error; on any exit
// other than 0 no output directory is left behind.
#include <stamp/tamp/PlanResultIO.h>
#include <stamp/tamp/PlanValidator.h>
#include <stamp/tamp/Planner.h>
#include <stamp/tamp/Report.h>
#include <stamp/tamp/SceneCheck.h>

#include <stamp/scene/Kinematics.h>
#include <stamp/scene/ReachEnvelope.h>
#include <stamp/scene/RobotModel.h>
#include <stamp/scene/SelfCollision.h>

#include <stamp/tools/PlanCommand.h>

#include <CLI/CLI.hpp>
#include <ompl/util/Console.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace fs = std::filesystem;
using namespace stamp::tamp;
using stamp::tools::PlanArgs;

namespace
{
    constexpr int kExitOk = 0;
    constexpr int kExitNoPlan = 1;
    constexpr int kExitBadInput = 2;

    /** Input errors of the command line itself (not of a file). */
    using UsageError = stamp::tools::CommandLineError;

    std::atomic<bool> gCancel{false};
    extern "C" void onInterrupt(int)
    {
        gCancel.store(true);
    }

    std::string fixed(double v, int digits)
    {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.*f", digits, v);
        return buf;
    }

    /** Shortest text that reads back to \a v (messages quote the value given). */
    std::string shortest(double v)
    {
        char buf[64];
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        return std::string(buf, r.ptr);
    }

    /** The files of one plan, written into a fresh directory next to DIR and moved into place
        only when all of them are complete, so DIR never holds a partial set. */
    class OutputDirectory
    {
    public:
        explicit OutputDirectory(fs::path dir) : dir_(std::move(dir))
        {
            std::error_code ec;
            probeWritable();
            if (fs::exists(dir_, ec))
            {
                if (!fs::is_directory(dir_, ec))
                    throw UsageError("--out " + dir_.string() + ": exists and is not a directory");
                // Replacing DIR deletes it: only a directory holding nothing but our outputs.
                for (const auto &entry : fs::directory_iterator(dir_, ec))
                    if (!isOutput(entry.path().filename().string()))
                        throw UsageError("--out " + dir_.string() + ": exists and holds '" +
                                         entry.path().filename().string() +
                                         "', which stamp did not write; choose another directory");
            }
        }

        /** Before any planning: the files will be written beside DIR (in the nearest folder
            that exists), so make and remove a folder there now. A long plan is not thrown away
            for a typo in --out, a file in the way or a read-only disk. Creates nothing that
            stays. */
        void probeWritable() const
        {
            const std::string flag = "--out " + dir_.string();
            fs::path existing = dir_.has_parent_path() ? dir_.parent_path() : fs::path(".");
            std::error_code ec;
            // Up to the nearest folder that exists; a relative path none of whose folders exist
            // yet (the README's stamp_out/wall in a fresh clone) is written in "." (which ends
            // the walk even when it cannot be stat'ed: the probe below then says why).
            while (existing != fs::path(".") && !fs::exists(existing, ec))
                existing = existing.has_parent_path() && existing != existing.parent_path() ? existing.parent_path()
                                                                                            : fs::path(".");
            if (!fs::is_directory(existing, ec))
                throw UsageError(flag + ": " + existing.string() + " is not a directory");
            const fs::path probe = existing / (".stamp-probe-" + std::to_string(::getpid()));
            if (::mkdir(probe.c_str(), 0700) != 0)
                throw UsageError(flag + ": cannot write in " + existing.string() + " (" + std::strerror(errno) + ")");
            ::rmdir(probe.c_str());
        }

        static bool isOutput(const std::string &name)
        {
            return name == "plan.json" || name == "trajectories.csv" || name == "schedule.svg" || name == "report.html";
        }

        /** Writes every file (name, content writer) and renames the set into place. */
        template <typename WriteAll>
        void commit(WriteAll &&writeAll)
        {
            const fs::path parent = dir_.has_parent_path() ? dir_.parent_path() : fs::path(".");
            fs::create_directories(parent);
            const std::string tag = "." + dir_.filename().string() + ".tmp-" + std::to_string(::getpid());
            const fs::path tmp = parent / tag;
            const fs::path old = parent / (tag + "-old");
            removeStaleTemporaries(parent, "." + dir_.filename().string() + ".tmp-");
            fs::remove_all(tmp);
            fs::create_directory(tmp);
            try
            {
                writeAll(tmp);
                if (gCancel.load())
                    throw std::runtime_error("interrupted while writing the outputs; nothing written");
                std::error_code ec;
                const bool replacing = fs::exists(dir_, ec);
                if (replacing)
                    fs::rename(dir_, old);
                fs::rename(tmp, dir_);
                if (replacing)
                    fs::remove_all(old);
            }
            catch (...)
            {
                std::error_code ec;
                fs::remove_all(tmp, ec);
                throw;
            }
        }

        const fs::path &path() const { return dir_; }

        /** Temporary folders `<prefix><pid>[-old]` of runs that were killed (their process is gone). */
        static void removeStaleTemporaries(const fs::path &parent, const std::string &prefix)
        {
            std::error_code ec;
            for (const auto &entry : fs::directory_iterator(parent, ec))
            {
                const std::string name = entry.path().filename().string();
                if (name.compare(0, prefix.size(), prefix) != 0)
                    continue;
                const std::string rest = name.substr(prefix.size());
                char *end = nullptr;
                const long pid = std::strtol(rest.c_str(), &end, 10);
                if (pid <= 0 || end == rest.c_str() || (*end != '\0' && std::strcmp(end, "-old") != 0))
                    continue;
                if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
                    fs::remove_all(entry.path(), ec);
            }
        }

    private:
        fs::path dir_;
    };

    void writeFile(const fs::path &path, const std::function<void(std::ostream &)> &write)
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        if (!f)
            throw std::runtime_error(path.string() + ": cannot open for writing");
        if (gCancel.load())
            throw std::runtime_error("interrupted while writing the outputs; nothing written");
        write(f);
        f.close();
        if (!f)
            throw std::runtime_error(path.string() + ": write failed");
    }

    /** Progress on stderr: a refreshing line on a terminal, else one line per subproblem. */
    class ProgressPrinter
    {
    public:
        explicit ProgressPrinter(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) == 1) {}
        void operator()(const PlannerProgress &p)
        {
            if (quiet_)
                return;
            std::string line = "[" + std::to_string(p.partsPlaced) + "/" + std::to_string(p.partsTotal) + " placed, " +
                               fixed(p.elapsed, 1) + " s] " + p.current;
            if (tty_)
            {
                if (line.size() > 110)
                    line = line.substr(0, 107) + "...";
                std::cerr << "\r\033[K" << line << std::flush;
                dirty_ = true;
            }
            else
            {
                // A log file gets a line when the count of placed parts changes (a placement or a
                // rewind), and otherwise at most one per 10 s of search.
                const auto now = std::chrono::steady_clock::now();
                if (p.partsPlaced != lastPlaced_ || now - lastLine_ > std::chrono::seconds(10))
                {
                    std::cerr << line << "\n";
                    lastPlaced_ = p.partsPlaced;
                    lastLine_ = now;
                }
            }
        }
        void finish()
        {
            if (dirty_)
                std::cerr << "\r\033[K" << std::flush;
            dirty_ = false;
        }

    private:
        bool quiet_;
        bool tty_;
        bool dirty_{false};
        std::size_t lastPlaced_{0};
        std::chrono::steady_clock::time_point lastLine_{std::chrono::steady_clock::now()};
    };

    void printSummary(const Problem &problem, const PlanResult &result, const RunInfo &run)
    {
        const PlanMetrics &m = result.plan.metrics;
        std::cout << "scene " << problem.name << ": " << problem.building.parts.size() << " parts, "
                  << problem.robots.size() << " robots, method " << run.method << ", seed " << run.seed << "\n";
        std::cout << "status: " << toString(result.status);
        if (!result.message.empty())
            std::cout << " (" << result.message << ")";
        std::cout << "\n";
        std::cout << "parts placed: " << result.plan.placementOrder.size() << "/" << problem.building.parts.size()
                  << ", tasks: " << result.plan.tasks.size() << "\n";
        if (result.solved())
            std::cout << "makespan: " << fixed(m.makespan, 2) << " s\n";
        std::cout << "compute time: keyframes " << fixed(m.keyframeSeconds, 2) << " s, path planning "
                  << fixed(m.pathPlanningSeconds, 2) << " s, post-processing " << fixed(m.postprocessSeconds, 2)
                  << " s, validation " << fixed(m.validationSeconds, 2) << " s, total " << fixed(m.totalSeconds, 2)
                  << " s (CPU " << fixed(m.cpuSeconds, 2) << " s, " << m.threads
                  << (m.threads == 1 ? " thread" : " threads") << ")\n";
        std::cout << "search: " << m.subproblemsTried << " subproblems tried, " << m.subproblemsInfeasible
                  << " infeasible, " << m.backtracks << " backtracks, " << m.keyframeSolves << " keyframe solves, "
                  << m.plannerIterations << " planner iterations";
        std::cout << "\n";
        std::cout << "robots:";
        for (std::size_t r = 0; r < problem.robots.size(); ++r)
        {
            std::cout << (r ? ", " : " ") << problem.robots[r].name << " ("
                      << fs::path(problem.robots[r].model->sourcePath()).stem().string();
            if (r < m.busyFraction.size())
                std::cout << ", busy " << fixed(100.0 * m.busyFraction[r], 0) << " %";
            std::cout << ")";
        }
        std::cout << "\n";
        std::cout << "validation: " << result.validation.summary() << "\n";
    }

    int runPlan(const PlanArgs &args)
    {
        PlannerOptions options = stamp::tools::plannerOptionsOf(args);
        // trajectories.csv has one row per step of the plan: a step below 1 ms fills the disk.
        if (!(args.csvStep >= 1e-3 && args.csvStep <= 60.0))
            throw UsageError("--csv-step: must be in [0.001, 60] s, got " + shortest(args.csvStep));
        for (const std::string &dir : args.robotPath)
        {
            std::error_code ec;
            if (!fs::is_directory(dir, ec))
                throw UsageError("--robot-path " + dir + ": not a directory");
        }

        SceneOverrides overrides;
        if (args.robotsGiven())
            overrides.robots = args.robots;
        if (args.partsGiven())
            overrides.parts = args.parts;
        overrides.robotPath = args.robotPath;
        const std::string scenePath = resolveScenePath(args.scene);
        const Problem problem = loadSceneFile(scenePath, overrides);

        const std::string sceneName = scenePath == args.scene ? fs::path(args.scene).stem().string() : args.scene;
        OutputDirectory out(args.out.empty() ? fs::path("stamp_out") / sceneName : fs::path(args.out));

        ProgressPrinter progress(args.quiet);
        options.progress = [&](const PlannerProgress &p) { progress(p); };
        options.cancel = &gCancel;
        std::signal(SIGINT, onInterrupt);
        std::signal(SIGTERM, onInterrupt);

        if (!args.quiet)
        {
            const auto standby = std::count_if(problem.robots.begin(), problem.robots.end(),
                                               [](const RobotSetup &robot) { return robot.standby; });
            std::cerr << "planning " << problem.name << " (" << problem.building.parts.size() << " parts, "
                      << problem.robots.size() << " robots"
                      << (standby > 0
                              ? ", " + std::to_string(standby) +
                                    (options.standbyInReserve ? " on standby" : " on standby, used as the others")
                              : std::string())
                      << "), time limit " << fixed(options.budgets.timeLimit, 0) << " s\n";
        }
        const PlanResult result = plan(problem, options);
        progress.finish();
        const RunInfo run = makeRunInfo(args.scene, options);
        printSummary(problem, result, run);
        if (args.verbose && result.solved())
            for (const InfeasibleChoice &c : result.infeasible)
                std::cout << "  failed: " << c.sequence << " [" << c.stage << "] " << c.reason << "\n";

        if (!result.solved() && !args.writeFailed)
        {
            std::cerr << "stamp: no plan: " << toString(result.status) << ": " << result.message << "\n";
            for (const InfeasibleChoice &c : result.infeasible)
                std::cerr << "  " << c.sequence << " [" << c.stage << "] " << c.reason << "\n";
            std::cerr << "stamp: nothing written (use --write-failed to keep the partial plan)\n";
            return kExitNoPlan;
        }
        // report.html needs three.js, vendored at build time; a build without it still writes
        // everything else (and says so) rather than failing a good plan.
        const bool report = reportAvailable();
        out.commit([&](const fs::path &dir) {
            writeFile(dir / "plan.json", [&](std::ostream &o) { writePlanJson(o, problem, result, run); });
            writeFile(dir / "trajectories.csv",
                      [&](std::ostream &o) { writeTrajectoriesCsv(o, problem, result.plan, args.csvStep); });
            writeFile(dir / "schedule.svg", [&](std::ostream &o) { o << scheduleSvg(problem, result.plan); });
            if (report)
            {
                ReportOptions options;
                options.title =
                    "stamp: " + problem.name + " (" + run.method + ", seed " + std::to_string(run.seed) + ")";
                writeFile(dir / "report.html",
                          [&](std::ostream &o) { o << reportHtml(problem, result.plan, options); });
            }
        });
        std::cout << "outputs: " << out.path().string() << "/ (plan.json, trajectories.csv, schedule.svg"
                  << (report ? ", report.html" : "") << ")\n";
        if (!report)
            std::cerr << "stamp: report.html not written: " << reportThreeVersion() << "\n";
        if (!result.solved())
        {
            std::cerr << "stamp: no plan: " << toString(result.status) << ": " << result.message << "\n";
            return kExitNoPlan;
        }
        return kExitOk;
    }

    /** --time-step may only make the collision check finer than the default (which is
        certified between its samples), and not absurdly fine for the plan at hand. */
    void checkTimeStep(double timeStep, double planEnd)
    {
        const double coarsest = ValidationOptions{}.timeStep;
        const auto g = [](double v) {
            char text[64];
            std::snprintf(text, sizeof text, "%g", v);
            return std::string(text);
        };
        if (!(std::isfinite(timeStep) && timeStep > 0.0 && timeStep <= coarsest))
            throw UsageError("--time-step " + g(timeStep) + ": must lie in (0, " + g(coarsest) +
                             "] s (the default is the coarsest step; a step may only make the check finer)");
        constexpr double kMaxSamples = 1e8;
        if (planEnd / timeStep > kMaxSamples)
            throw UsageError("--time-step " + g(timeStep) + ": " + g(planEnd / timeStep) + " samples for a plan of " +
                             g(planEnd) + " s, more than " + g(kMaxSamples));
    }

    int runValidate(const std::string &path, bool all, bool timeStepGiven, double timeStep, unsigned int threads)
    {
        if (timeStepGiven)
            checkTimeStep(timeStep, 0.0);
        const PlanFile file = readPlanJson(path);
        ValidationOptions options;
        options.collectAll = all;
        options.threads = resolvedThreads(threads);
        if (timeStepGiven)
        {
            checkTimeStep(timeStep, file.plan.endTime());
            options.timeStep = timeStep;
        }
        const ValidationReport report = validatePlan(file.problem, file.plan, options);
        std::cout << path << ": " << report.summary() << "\n";
        if (report.ok)
            return kExitOk;
        for (const Violation &v : report.violations)
            std::cout << "  " << toString(v.kind) << ": " << v.message << "\n";
        return kExitNoPlan;
    }

    /** `stamp robot check FILE.urdf`: loads the model as the planner does (sidecar required)
        and prints what a user needs before planning with it. Exit 0 when it loads and nothing
        is wrong, 1 when it loads with problems, 2 when it cannot be loaded. */
    int runRobotCheck(const std::string &urdfPath)
    {
        namespace sc = stamp::scene;
        std::shared_ptr<const sc::RobotModel> model;
        try
        {
            sc::LoadOptions load;
            load.requireSidecar = true;
            model = sc::RobotModel::loadFile(urdfPath, load);
        }
        catch (const sc::ModelError &e)
        {
            std::cout << "problem: " << e.what() << "\n";
            std::cerr << "stamp: error: " << e.what() << "\n";
            return kExitBadInput;
        }
        const std::string urdf = model->sourcePath();
        std::vector<std::string> problems;
        auto at = [&](int line) { return urdf + (line > 0 ? ":" + std::to_string(line) : std::string()); };

        std::cout << "robot " << model->name() << " (" << urdf << ", sidecar " << model->sidecarPath() << ")\n";
        std::cout << "joints: " << model->dof() << " moving, in q order:\n";
        for (int k = 0; k < model->dof(); ++k)
        {
            const sc::Joint &j = model->joint(model->activeJoints()[static_cast<std::size_t>(k)]);
            const bool linear = j.type == sc::JointType::Prismatic;
            const std::string unit = linear ? "m" : "rad";
            std::cout << "  " << j.name << ": " << toString(j.type) << ", limits ";
            if (std::isfinite(j.lower) && std::isfinite(j.upper))
                std::cout << "[" << shortest(j.lower) << ", " << shortest(j.upper) << "] " << unit;
            else
                std::cout << "none (unbounded)";
            std::cout << ", speed " << shortest(j.maxVelocity) << " " << unit << "/s, home "
                      << shortest(model->home()[k]) << " " << unit << " (" << at(j.line) << ")\n";
            if (j.maxVelocity > (linear ? 10.0 : 20.0))
                problems.push_back(at(j.line) + ": joint '" + j.urdfName + "': speed " + shortest(j.maxVelocity) + " " +
                                   unit + "/s is implausibly high (the planner moves joints at up to this speed)");
        }
        std::size_t fixedJoints = 0;
        for (const sc::Joint &j : model->joints())
            fixedJoints += j.type == sc::JointType::Fixed ? 1 : 0;
        if (fixedJoints > 0)
            std::cout << "  (and " << fixedJoints << " fixed)\n";
        if (sc::hasPlanarBase(*model))
            std::cout << "mobile base: the first three joints (x, y, yaw) carry the base pose\n";

        std::cout << "end effectors:";
        if (model->endEffectors().empty())
        {
            std::cout << " none\n";
            problems.push_back(model->sidecarPath() +
                               ": end_effectors: none declared (the robot cannot pick or place)");
        }
        else
            std::cout << "\n";
        for (const sc::EndEffector &ee : model->endEffectors())
        {
            const Eigen::Vector3d o = ee.X_link_tool.translation();
            std::cout << "  " << ee.name << ": " << sc::toString(ee.type) << " on link " << ee.linkName << ", tool at ("
                      << shortest(o.x()) << ", " << shortest(o.y()) << ", " << shortest(o.z()) << ") m";
            if (ee.type == sc::EndEffectorType::TwoFinger)
                std::cout << ", opening " << shortest(ee.minOpening) << " .. " << shortest(ee.maxOpening) << " m";
            std::cout << "\n";
        }
        std::cout << "capabilities:";
        for (const std::string &c : model->capabilities())
            std::cout << " " << c;
        std::cout << (model->capabilities().empty() ? " none" : "") << "\n";
        if (!model->hasCapability("pick") && !model->hasCapability("place"))
            problems.push_back(model->sidecarPath() +
                               ": capabilities: neither pick nor place (the planner gives it no task)");

        for (const sc::EndEffector &ee : model->endEffectors())
        {
            const sc::ReachEnvelope r = sc::reachEnvelope(*model, ee);
            std::cout << "reach of '" << ee.name << "' (" << r.samples << " samples, base frame"
                      << (r.planarBase ? " with the base at x = y = yaw = 0" : "") << "): tool height "
                      << fixed(r.minHeight, 3) << " .. " << fixed(r.maxHeight, 3) << " m, radius from the base "
                      << fixed(r.minRadius, 3) << " .. " << fixed(r.maxRadius, 3) << " m; never farther than "
                      << fixed(r.bound, 3) << " m from the base origin";
            if (r.planarBase)
                std::cout << "; base travel x [" << shortest(r.baseMin.x()) << ", " << shortest(r.baseMax.x())
                          << "] m, y [" << shortest(r.baseMin.y()) << ", " << shortest(r.baseMax.y()) << "] m";
            std::cout << "\n";
            if (r.maxHeight < 0.0)
                problems.push_back(model->sidecarPath() + ": end effector '" + ee.name +
                                   "': the tool never gets above the base (z = 0)");
        }

        const sc::SelfCollisionPairs &pairs = model->selfCollisionReport();
        std::cout << "self-collision: " << pairs.checked.size() << " link pairs checked, " << pairs.excluded.size()
                  << " excluded\n";
        for (const sc::LinkPair &p : pairs.checked)
            std::cout << "  check " << model->link(p.a).name << " - " << model->link(p.b).name << "\n";
        for (const sc::ExcludedPair &p : pairs.excluded)
            std::cout << "  skip  " << model->link(p.pair.a).name << " - " << model->link(p.pair.b).name << " ("
                      << sc::toString(p.why) << ")\n";
        {
            sc::Kinematics kin(model);
            kin.update(model->home());
            const sc::SelfCollisionChecker checker(*model);
            for (const sc::LinkPair &p : checker.collidingPairs(kin, pairs.checked))
                problems.push_back(at(model->link(p.a).line) + ": link '" + model->link(p.a).name +
                                   "' collides with '" + model->link(p.b).name +
                                   "' at the home configuration (sidecar 'home')");
        }
        for (const sc::Link &l : model->links())
            if (!l.hasGeometry() && l.childJoints.empty() && l.parentJoint >= 0)
                problems.push_back(at(l.line) + ": link '" + l.name +
                                   "': a tip link without collision geometry (nothing of it is checked)");

        std::cout << "problems: " << (problems.empty() ? "none" : std::to_string(problems.size())) << "\n";
        for (const std::string &p : problems)
            std::cout << "  " << p << "\n";
        return problems.empty() ? kExitOk : kExitNoPlan;
    }

    int runScenes()
    {
        std::size_t width = 0;
        const std::vector<BuiltinScene> scenes = builtinScenes();
        for (const BuiltinScene &s : scenes)
            width = std::max(width, s.name.size());
        for (const BuiltinScene &s : scenes)
            std::cout << s.name << std::string(width + 2 - s.name.size(), ' ') << s.description << "\n";
        std::cout << "(scene files and robot models in " << resourceDirectory() << ")\n";
        return kExitOk;
    }
    /** Every subcommand of `stamp` and what it was given. */
    struct CommandLine
    {
        CLI::App app{"stamp: Space-Time Assembly Multi-robot Planner"};
        PlanArgs plan;
        CLI::App *planCommand{nullptr};
        std::string planPath;
        bool all{false};
        double timeStep{0.0};
        unsigned int validateThreads{0};
        CLI::App *validateCommand{nullptr};
        CLI::App *scenesCommand{nullptr};
        std::string robotFile;
        CLI::App *robotCheckCommand{nullptr};
    };

    void defineCommands(CommandLine &commandLine)
    {
        CLI::App &app = commandLine.app;
        app.require_subcommand(1);
        app.set_version_flag("--version", std::string("stamp ") + stampVersion());

        commandLine.planCommand = stamp::tools::addPlanCommand(app, commandLine.plan);

        CLI::App *validate = app.add_subcommand("validate", "re-check a plan.json with the independent validator");
        validate->add_option("plan", commandLine.planPath, "plan.json (or the output directory holding it)")
            ->required();
        validate->add_flag("--all", commandLine.all, "list every violation, not only the first");
        validate->add_option("--time-step", commandLine.timeStep,
                             "s, a finer collision check step than the default 0.01, in (0, 0.01] (the sweep is "
                             "certified between its samples at any step)");
        validate
            ->add_option("--threads", commandLine.validateThreads,
                         "threads sharing the collision sweep, in [0, 64]; 0 (default): one per core, at most 4 "
                         "(the report is the one of one thread)")
            ->check(CLI::Range(0u, 64u));
        commandLine.validateCommand = validate;

        commandLine.scenesCommand = app.add_subcommand("scenes", "list the built-in scenes");

        CLI::App *robot = app.add_subcommand("robot", "inspect a robot model");
        robot->require_subcommand(1);
        CLI::App *robotCheck = robot->add_subcommand(
            "check",
            "load FILE.urdf (and its sidecar) as the planner does and print its joints, tools, reach, "
            "self-collision pairs and problems");
        robotCheck
            ->add_option("urdf", commandLine.robotFile, "the robot's URDF file (sidecar <stem>.robot.json beside it)")
            ->required();
        commandLine.robotCheckCommand = robotCheck;
    }

    /** CLI11 says only "A subcommand is required" for `stamp frob`: name the word it did not know. */
    bool knownCommand(const CLI::App &app, int argc, char **argv)
    {
        if (argc <= 1 || argv[1][0] == '-')
            return true;
        const std::string word = argv[1];
        for (const CLI::App *sub : app.get_subcommands({}))
            if (sub->get_name() == word)
                return true;
        std::cerr << "stamp: error: unknown command '" << word
                  << "' (known: plan, validate, scenes, robot; see stamp --help)\n";
        return false;
    }

    /** Parses the command line: an exit code when stamp is done (help, version, a parse error),
        nothing when a subcommand is to run. */
    std::optional<int> parseCommandLine(CommandLine &commandLine, int argc, char **argv)
    {
        if (!knownCommand(commandLine.app, argc, argv))
            return kExitBadInput;
        try
        {
            commandLine.app.parse(argc, argv);
        }
        catch (const CLI::CallForHelp &e)
        {
            return commandLine.app.exit(e);
        }
        catch (const CLI::CallForAllHelp &e)
        {
            return commandLine.app.exit(e);
        }
        catch (const CLI::CallForVersion &e)
        {
            return commandLine.app.exit(e);
        }
        catch (const CLI::ParseError &e)
        {
            std::cerr << "stamp: error: " << e.what() << " (see stamp --help)\n";
            return kExitBadInput;
        }
        return std::nullopt;
    }

    int runCommand(CommandLine &commandLine)
    {
        if (commandLine.planCommand->parsed())
            return runPlan(commandLine.plan);
        if (commandLine.validateCommand->parsed())
        {
            std::string path = commandLine.planPath;
            std::error_code ec;
            if (fs::is_directory(path, ec))
                path = (fs::path(path) / "plan.json").string();
            return runValidate(path, commandLine.all, commandLine.validateCommand->count("--time-step") > 0,
                               commandLine.timeStep, commandLine.validateThreads);
        }
        if (commandLine.scenesCommand->parsed())
            return runScenes();
        if (commandLine.robotCheckCommand->parsed())
            return runRobotCheck(commandLine.robotFile);
        return kExitBadInput;
    }

    /** Runs the parsed subcommand; bad input (a scene or plan file, the command line, the problem,
        the output directory) is one line and exit 2, anything else exit 1. */
    int runReportingErrors(CommandLine &commandLine)
    {
        try
        {
            return runCommand(commandLine);
        }
        catch (const SceneError &e)
        {
            std::cerr << "stamp: error: " << e.what() << "\n";
        }
        catch (const PlanFileError &e)
        {
            std::cerr << "stamp: error: " << e.what() << "\n";
        }
        catch (const UsageError &e)
        {
            std::cerr << "stamp: error: " << e.what() << "\n";
        }
        catch (const ProblemError &e)
        {
            std::cerr << "stamp: error: " << e.what() << "\n";
        }
        catch (const fs::filesystem_error &e)
        {
            // The output directory cannot be made or replaced (permissions, a file in the way).
            std::cerr << "stamp: error: " << e.what() << "\n";
        }
        catch (const std::exception &e)
        {
            // Anything else (an I/O failure while writing, a library error) is not the user's input.
            std::cerr << "stamp: failed: " << e.what() << "\n";
            return kExitNoPlan;
        }
        return kExitBadInput;
    }
}  // namespace

int main(int argc, char **argv)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    CommandLine commandLine;
    defineCommands(commandLine);
    if (const std::optional<int> done = parseCommandLine(commandLine, argc, argv))
        return *done;
    return runReportingErrors(commandLine);
}
