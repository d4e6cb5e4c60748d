// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tamp/Report.h>

#include <stamp/scene/Kinematics.h>
#include <stamp/scene/TriangleMesh.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

// Generated from tamp/report/ by EmbedAssets.cmake (see Report.cmake).
namespace stamp::tamp::report_assets
{
    extern const bool haveThree;
    extern const char threeVersion[];
    extern const char pageTemplate[];
    extern const std::size_t pageTemplateSize;
    extern const char pageScript[];
    extern const std::size_t pageScriptSize;
    extern const char threeModule[];
    extern const std::size_t threeModuleSize;
    extern const char orbitControls[];
    extern const std::size_t orbitControlsSize;
}  // namespace stamp::tamp::report_assets

namespace stamp::tamp
{
    namespace
    {
        using scene::TaskKind;

        /** Resolution of the embedded poses: 0.1 mm, and 1e-4 per quaternion component (about
            0.2 mrad). */
        constexpr double kPoseUnit = 1e-4;

        // ---- text helpers ------------------------------------------------------------------------

        /** Fixed-point with trailing zeros removed: the JSON and SVG stay compact and
            deterministic (no exponent notation, no "-0"). */
        std::string num(double value, int decimals = 4)
        {
            if (!std::isfinite(value))
                return "0";
            char buffer[64];
            std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
            std::string s(buffer);
            if (s.find('.') != std::string::npos)
            {
                while (!s.empty() && s.back() == '0')
                    s.pop_back();
                if (!s.empty() && s.back() == '.')
                    s.pop_back();
            }
            if (s == "-0" || s.empty())
                s = "0";
            return s;
        }

        std::string xmlEscape(const std::string &text)
        {
            std::string out;
            out.reserve(text.size());
            for (char c : text)
            {
                switch (c)
                {
                    case '&':
                        out += "&amp;";
                        break;
                    case '<':
                        out += "&lt;";
                        break;
                    case '>':
                        out += "&gt;";
                        break;
                    case '"':
                        out += "&quot;";
                        break;
                    case '\'':
                        out += "&#39;";
                        break;
                    default:
                        out += c;
                }
            }
            return out;
        }

        /** A JSON string literal; '<' and '>' are escaped too, so a name can never close the
            <script> element the JSON is embedded in. */
        std::string jsonString(const std::string &text)
        {
            std::string out = "\"";
            for (unsigned char c : text)
            {
                if (c == '"' || c == '\\')
                {
                    out += '\\';
                    out += static_cast<char>(c);
                }
                else if (c < 0x20 || c == '<' || c == '>' || c == '&')
                {
                    char buffer[8];
                    std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
                    out += buffer;
                }
                else
                    out += static_cast<char>(c);
            }
            return out + "\"";
        }

        /** Script text embedded in a <script> element: "</script" would end the element early.
            "<\/" means the same as "</" in every JavaScript context where it can occur (strings,
            template literals, regular expressions, comments). "<!--" would switch the HTML parser
            into its escaped script states, where "</script>" may no longer end the element; the
            embedded files have none (and a module cannot contain one outside strings), so one
            is refused rather than rewritten. */
        std::string scriptSafe(const char *text, std::size_t size, const char *what)
        {
            std::string s(text, size);
            if (s.find("<!--") != std::string::npos)
                throw std::logic_error(std::string("report: the embedded ") + what + " contains \"<!--\"");
            std::string out;
            out.reserve(s.size());
            for (std::size_t i = 0; i < s.size(); ++i)
            {
                if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/')
                {
                    out += "<\\/";
                    ++i;
                }
                else
                    out += s[i];
            }
            return out;
        }

        /** How the schedule draws a task kind: its CSS class (report.js filters on it), its
            legend label and its bar colour. */
        struct KindStyle
        {
            const char *cssClass;
            const char *label;
            const char *colour;
        };

        KindStyle kindStyle(TaskKind kind)
        {
            switch (kind)
            {
                case TaskKind::Pick:
                    return {"pick", "pick", "#6baed6"};
                case TaskKind::Place:
                    return {"place", "place", "#74c476"};
                case TaskKind::Retract:
                    return {"retract", "retract", "#bdbdbd"};
                case TaskKind::HandoverGive:
                    return {"handover-give", "handover (give)", "#fd8d3c"};
                case TaskKind::HandoverTake:
                    return {"handover-take", "handover (take)", "#f2b134"};
            }
            return {"other", "other", "#ffffff"};
        }

        /** 1, 2 or 5 times a power of ten, so the axis has at most about 10 ticks. */
        double tickStep(double span)
        {
            const double raw = span / 10.0;
            const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
            for (double m : {1.0, 2.0, 5.0, 10.0})
                if (m * magnitude >= raw)
                    return m * magnitude;
            return 10.0 * magnitude;
        }

        void checkTasks(const Problem &problem, const Plan &plan)
        {
            for (const TaskRecord &task : plan.tasks)
            {
                if (task.robot >= problem.robots.size())
                    throw std::invalid_argument("report: a task names robot " + std::to_string(task.robot) + " of " +
                                                std::to_string(problem.robots.size()));
                if (task.part >= problem.building.parts.size())
                    throw std::invalid_argument("report: a task names part " + std::to_string(task.part) + " of " +
                                                std::to_string(problem.building.parts.size()));
            }
        }

        // ---- poses, sampling and thinning -----------------------------------------------------------

        struct Pose
        {
            Eigen::Vector3d p{Eigen::Vector3d::Zero()};
            Eigen::Quaterniond q{Eigen::Quaterniond::Identity()};
        };

        Pose toPose(const Eigen::Isometry3d &X)
        {
            Pose pose;
            pose.p = X.translation();
            pose.q = Eigen::Quaterniond(X.rotation()).normalized();
            return pose;
        }

        double angleBetween(const Eigen::Quaterniond &a, const Eigen::Quaterniond &b)
        {
            const double d = std::min(1.0, std::abs(a.dot(b)));
            return 2.0 * std::acos(d);
        }

        /** Indices of the samples to keep so that interpolating between kept neighbours (lerp of
            the position, slerp of the rotation, over time) stays within the tolerances at every
            sample (Douglas-Peucker over time). First and last are always kept. */
        std::vector<std::size_t> thinKeys(const std::vector<Pose> &samples, const std::vector<double> &times,
                                          double positionTolerance, double angleTolerance)
        {
            const std::size_t n = samples.size();
            std::vector<char> keep(n, 0);
            keep.front() = 1;
            keep.back() = 1;
            // A zero tolerance still merges exact repeats (a resting part), nothing else.
            const double pTol = std::max(positionTolerance, 1e-12);
            const double aTol = std::max(angleTolerance, 1e-12);
            std::vector<std::pair<std::size_t, std::size_t>> stack{{0, n - 1}};
            while (!stack.empty())
            {
                const auto [a, b] = stack.back();
                stack.pop_back();
                if (b < a + 2)
                    continue;
                std::size_t worst = 0;
                double worstError = 1.0;
                const double span = times[b] - times[a];
                for (std::size_t i = a + 1; i < b; ++i)
                {
                    const double u = span > 0.0 ? (times[i] - times[a]) / span : 0.0;
                    const Eigen::Vector3d p = (1.0 - u) * samples[a].p + u * samples[b].p;
                    const Eigen::Quaterniond q = samples[a].q.slerp(u, samples[b].q);
                    const double error =
                        std::max((p - samples[i].p).norm() / pTol, angleBetween(q, samples[i].q) / aTol);
                    if (error > worstError)
                    {
                        worstError = error;
                        worst = i;
                    }
                }
                if (worst != 0)
                {
                    keep[worst] = 1;
                    stack.emplace_back(a, worst);
                    stack.emplace_back(worst, b);
                }
            }
            std::vector<std::size_t> keys;
            for (std::size_t i = 0; i < n; ++i)
                if (keep[i])
                    keys.push_back(i);
            return keys;
        }

        /** Linear interpolation of a trajectory at t, holding the ends (Plan's convention). */
        void configurationAt(const scene::Trajectory &trajectory, const Eigen::VectorXd &q_initial, double t,
                             Eigen::VectorXd &q)
        {
            if (trajectory.times.empty())
            {
                q = q_initial;
                return;
            }
            scene::interpolate(trajectory, t, q);
        }

        /** A body of the playback: its shapes (JSON, in the body frame) and world poses per frame. */
        struct Body
        {
            std::string name;
            std::string kind;  // robot, part, static, ground
            std::size_t index{0};
            std::string shapesJson;
            std::vector<Pose> samples;
            std::string statesJson;  // parts: [[t, state], ...]
        };

        void appendPose(std::string &out, const Pose &pose)
        {
            out += num(pose.p.x());
            out += ',';
            out += num(pose.p.y());
            out += ',';
            out += num(pose.p.z());
            out += ',';
            out += num(pose.q.x());
            out += ',';
            out += num(pose.q.y());
            out += ',';
            out += num(pose.q.z());
            out += ',';
            out += num(pose.q.w());
        }

        bool isIdentity(const Eigen::Isometry3d &X)
        {
            return X.translation().norm() < 1e-9 && (X.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-9;
        }

        /** One shape as JSON: {"type":..., sizes, "pose":[7]} (pose omitted when identity). Meshes
            carry their triangles (given, or read from the shape's file). */
        std::string shapeJson(const scene::Shape &shape, const Eigen::Isometry3d &X_body_shape,
                              std::shared_ptr<const scene::TriangleMesh> mesh)
        {
            std::string s = "{";
            using Type = scene::Shape::Type;
            switch (shape.type)
            {
                case Type::Box:
                    s += "\"type\":\"box\",\"size\":[" + num(shape.size.x()) + "," + num(shape.size.y()) + "," +
                         num(shape.size.z()) + "]";
                    break;
                case Type::Cylinder:
                    s += "\"type\":\"cylinder\",\"radius\":" + num(shape.radius) + ",\"length\":" + num(shape.length);
                    break;
                case Type::Sphere:
                    s += "\"type\":\"sphere\",\"radius\":" + num(shape.radius);
                    break;
                case Type::Capsule:
                    s += "\"type\":\"capsule\",\"radius\":" + num(shape.radius) + ",\"length\":" + num(shape.length);
                    break;
                case Type::Mesh:
                {
                    if (!mesh)
                    {
                        try
                        {
                            mesh = scene::loadTriangleMesh(shape.meshPath, shape.scale);
                        }
                        catch (const std::exception &)
                        {
                            return "";  // drawn without this shape rather than no report at all
                        }
                    }
                    s += "\"type\":\"mesh\",\"vertices\":[";
                    for (std::size_t i = 0; i < mesh->vertices.size(); ++i)
                    {
                        const Eigen::Vector3d &v = mesh->vertices[i];
                        s += (i ? "," : "") + num(v.x()) + "," + num(v.y()) + "," + num(v.z());
                    }
                    s += "],\"triangles\":[";
                    for (std::size_t i = 0; i < mesh->triangles.size(); ++i)
                    {
                        const Eigen::Vector3i &f = mesh->triangles[i];
                        s += (i ? "," : "") + std::to_string(f.x()) + "," + std::to_string(f.y()) + "," +
                             std::to_string(f.z());
                    }
                    s += "]";
                    break;
                }
            }
            if (!isIdentity(X_body_shape))
            {
                s += ",\"pose\":[";
                appendPose(s, toPose(X_body_shape));
                s += "]";
            }
            return s + "}";
        }

        std::string shapesJson(const std::vector<scene::PlacedShape> &shapes,
                               const std::vector<std::shared_ptr<const scene::TriangleMesh>> &meshes = {})
        {
            std::string s = "[";
            bool first = true;
            for (std::size_t i = 0; i < shapes.size(); ++i)
            {
                const std::string one =
                    shapeJson(shapes[i].shape, shapes[i].X_parent_shape, i < meshes.size() ? meshes[i] : nullptr);
                if (one.empty())
                    continue;
                s += (first ? "" : ",") + one;
                first = false;
            }
            return s + "]";
        }

        /** Everything sampled: the frame times and the bodies. */
        struct Playback
        {
            std::vector<double> times;
            std::vector<Body> bodies;
            double endTime{0.0};
        };

        /** The report's options in range and the plan of the problem's shape (one trajectory per
            robot, phases per part, tasks naming both). */
        void checkPlaybackInput(const Problem &problem, const Plan &plan, const ReportOptions &options)
        {
            if (!(options.frameRate > 0.0 && options.frameRate <= 1000.0))
                throw std::invalid_argument("report: frameRate must be in (0, 1000], got " + num(options.frameRate));
            if (!(options.positionTolerance >= 0.0 && options.positionTolerance <= 0.1) ||
                !(options.angleTolerance >= 0.0 && options.angleTolerance <= 0.1))
                throw std::invalid_argument("report: positionTolerance and angleTolerance must be in [0, 0.1]");
            if (plan.robotTrajectories.size() != problem.robots.size())
                throw std::invalid_argument("report: the plan has " + std::to_string(plan.robotTrajectories.size()) +
                                            " robot trajectories for " + std::to_string(problem.robots.size()) +
                                            " robots");
            if (plan.partPhases.size() != problem.building.parts.size())
                throw std::invalid_argument("report: the plan has phases for " +
                                            std::to_string(plan.partPhases.size()) + " parts, the problem has " +
                                            std::to_string(problem.building.parts.size()));
            checkTasks(problem, plan);
        }

        /** Frame times k / frameRate up to the end time (the last clamped to it), at least two. */
        std::vector<double> frameTimes(double endTime, double frameRate)
        {
            const double frames = std::ceil(endTime * frameRate - 1e-9) + 1.0;
            if (frames > 2e6)
                throw std::invalid_argument("report: " + num(frames, 0) + " frames; lower frameRate");
            const std::size_t n = std::max<std::size_t>(2, static_cast<std::size_t>(frames));
            std::vector<double> times(n);
            for (std::size_t k = 0; k < n; ++k)
                times[k] = std::min(static_cast<double>(k) / frameRate, endTime);
            return times;
        }

        /** Per robot: its tool pose at every frame (empty without an end effector). */
        using ToolPoses = std::vector<std::vector<Eigen::Isometry3d>>;

        /** Robot r's bodies: FK of every link with geometry at every frame, appended to the
            playback. Returns its tool poses, kept for the parts it carries (none without an end
            effector). */
        std::vector<Eigen::Isometry3d> sampleRobot(const Problem &problem, const Plan &plan, std::size_t r,
                                                   Playback &playback)
        {
            const std::size_t n = playback.times.size();
            const RobotSetup &robot = problem.robots[r];
            if (!robot.model)
                throw std::invalid_argument("report: robot '" + robot.name + "' has no model");
            const scene::RobotModel &model = *robot.model;
            scene::Kinematics kinematics(robot.model, robot.X_world_base);
            const scene::EndEffector *ee = nullptr;
            if (!model.endEffectors().empty())
                ee = model.findEndEffector(robot.endEffector.empty() ? model.endEffectors().front().name
                                                                     : robot.endEffector);
            const Eigen::VectorXd q_initial = robot.initialConfiguration();
            const scene::Trajectory &trajectory = plan.robotTrajectories[r];
            for (const Eigen::VectorXd &q : trajectory.positions)
                if (q.size() != model.dof())
                    throw std::invalid_argument("report: robot '" + robot.name + "': a trajectory point has " +
                                                std::to_string(q.size()) + " values for " +
                                                std::to_string(model.dof()) + " joints");
            if (trajectory.positions.size() != trajectory.times.size())
                throw std::invalid_argument("report: robot '" + robot.name + "': times and positions differ in size");

            const std::size_t firstBody = playback.bodies.size();
            std::vector<int> links;
            for (std::size_t l = 0; l < model.links().size(); ++l)
            {
                const scene::Link &link = model.links()[l];
                if (!link.hasGeometry())
                    continue;
                links.push_back(static_cast<int>(l));
                Body body;
                body.name = robot.name + "/" + link.name;
                body.kind = "robot";
                body.index = r;
                body.shapesJson = shapesJson(link.collision, link.meshes);
                body.samples.resize(n);
                playback.bodies.push_back(std::move(body));
            }
            std::vector<Eigen::Isometry3d> toolPoses(ee ? n : 0);
            Eigen::VectorXd q(model.dof());
            for (std::size_t k = 0; k < n; ++k)
            {
                configurationAt(trajectory, q_initial, playback.times[k], q);
                kinematics.update(q);
                for (std::size_t i = 0; i < links.size(); ++i)
                    playback.bodies[firstBody + i].samples[k] = toPose(kinematics.linkPose(links[i]));
                if (ee)
                    toolPoses[k] = kinematics.toolPose(*ee);
            }
            return toolPoses;
        }

        /** Part p: its resting pose or its carrier's tool pose * X_ee_part at every frame, phase
            by phase, and its states: waiting (0) until the first carry, carried (1), placed (2)
            afterwards. */
        Body samplePart(const Problem &problem, const Plan &plan, std::size_t p, const std::vector<double> &times,
                        const ToolPoses &toolPoses)
        {
            const std::size_t n = times.size();
            const Part &part = problem.building.parts[p];
            const std::vector<scene::PartPhase> &phases = plan.partPhases[p];
            Body body;
            body.name = part.name;
            body.kind = "part";
            body.index = p;
            body.shapesJson = shapesJson({scene::PlacedShape{part.shape, Eigen::Isometry3d::Identity()}});
            body.samples.resize(n);
            for (const scene::PartPhase &phase : phases)
                if (phase.mode == scene::PartPhase::Mode::Carried &&
                    (phase.robot >= problem.robots.size() || toolPoses[phase.robot].empty()))
                    throw std::invalid_argument("report: part '" + part.name +
                                                "' is carried by a robot without end effector (index " +
                                                std::to_string(phase.robot) + ")");
            std::size_t phase = 0;
            for (std::size_t k = 0; k < n; ++k)
            {
                const double t = times[k];
                while (phase + 1 < phases.size() && phases[phase + 1].start <= t)
                    ++phase;
                if (phases.empty() || (phase == 0 && phases[0].start > t))
                    body.samples[k] = toPose(part.X_world_start);
                else if (phases[phase].mode == scene::PartPhase::Mode::Resting)
                    body.samples[k] = toPose(phases[phase].X_world_part);
                else
                    body.samples[k] = toPose(toolPoses[phases[phase].robot][k] * phases[phase].X_ee_part);
            }
            body.statesJson = "[[0,0]";
            int last = 0;
            bool carriedOnce = false;
            for (const scene::PartPhase &ph : phases)
            {
                const bool carried = ph.mode == scene::PartPhase::Mode::Carried;
                carriedOnce = carriedOnce || carried;
                const int state = carried ? 1 : (carriedOnce ? 2 : 0);
                if (state != last)
                    body.statesJson += ",[" + num(ph.start) + "," + std::to_string(state) + "]";
                last = state;
            }
            body.statesJson += "]";
            return body;
        }

        /** A slab under everything that ever is anywhere in \a bodies, with a margin (the
            planner's ground is much larger, but a 200 m slab would dwarf the scene). */
        Body groundBody(const std::vector<Body> &bodies)
        {
            Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
            Eigen::Vector2d hi = -lo;
            for (const Body &body : bodies)
                for (const Pose &pose : body.samples)
                {
                    lo = lo.cwiseMin(pose.p.head<2>());
                    hi = hi.cwiseMax(pose.p.head<2>());
                }
            if (lo.x() > hi.x())
                lo = hi = Eigen::Vector2d::Zero();
            const Eigen::Vector2d centre = 0.5 * (lo + hi);
            const Eigen::Vector2d size = ((hi - lo).array() + 3.0).max(6.0);
            Body body;
            body.name = "ground";
            body.kind = "ground";
            body.shapesJson = shapesJson(
                {scene::PlacedShape{scene::Shape::box(Eigen::Vector3d(size.x(), size.y(), 0.02)),
                                    Eigen::Isometry3d(Eigen::Translation3d(centre.x(), centre.y(), -0.01))}});
            body.samples.assign(1, Pose{});
            return body;
        }

        /** Quaternion signs made continuous, so neighbouring keys interpolate the short way and
            rounding does not flip them. */
        void makeQuaternionsContinuous(std::vector<Body> &bodies)
        {
            for (Body &body : bodies)
                for (std::size_t k = 1; k < body.samples.size(); ++k)
                    if (body.samples[k].q.dot(body.samples[k - 1].q) < 0.0)
                        body.samples[k].q.coeffs() = -body.samples[k].q.coeffs();
        }

        Playback samplePlayback(const Problem &problem, const Plan &plan, const ReportOptions &options)
        {
            checkPlaybackInput(problem, plan, options);
            Playback playback;
            playback.endTime = std::max(0.0, plan.endTime());
            playback.times = frameTimes(playback.endTime, options.frameRate);
            ToolPoses toolPoses(problem.robots.size());
            for (std::size_t r = 0; r < problem.robots.size(); ++r)
                toolPoses[r] = sampleRobot(problem, plan, r, playback);
            for (std::size_t p = 0; p < problem.building.parts.size(); ++p)
                playback.bodies.push_back(samplePart(problem, plan, p, playback.times, toolPoses));
            for (std::size_t s = 0; s < problem.statics.size(); ++s)
            {
                const StaticBody &statik = problem.statics[s];
                Body body;
                body.name = statik.name;
                body.kind = "static";
                body.index = s;
                body.shapesJson = shapesJson(statik.shapes);
                body.samples.assign(1, toPose(statik.X_world_body));
                playback.bodies.push_back(std::move(body));
            }
            if (problem.ground)
                playback.bodies.push_back(groundBody(playback.bodies));
            makeQuaternionsContinuous(playback.bodies);
            return playback;
        }

        std::string metricsHtml(const Problem &problem, const Plan &plan)
        {
            const PlanMetrics &m = plan.metrics;
            std::string s = "<table class=\"metrics\">\n";
            const auto row = [&s](const std::string &name, const std::string &value) {
                s += "<tr><th>" + xmlEscape(name) + "</th><td>" + xmlEscape(value) + "</td></tr>\n";
            };
            row("makespan", num(m.makespan, 2) + " s");
            row("robots", std::to_string(problem.robots.size()));
            row("parts", std::to_string(problem.building.parts.size()) + " (" +
                             std::to_string(plan.placementOrder.size()) + " placed)");
            row("tasks", std::to_string(plan.tasks.size()));
            row("compute time", num(m.totalSeconds, 2) + " s");
            row("  keyframes", num(m.keyframeSeconds, 2) + " s");
            row("  path planning", num(m.pathPlanningSeconds, 2) + " s");
            row("  post-processing", num(m.postprocessSeconds, 2) + " s");
            row("  validation", num(m.validationSeconds, 2) + " s");
            row("subproblems tried", std::to_string(m.subproblemsTried));
            row("infeasible", std::to_string(m.subproblemsInfeasible));
            row("revisited", std::to_string(m.subproblemsRevisited));
            row("backtracks", std::to_string(m.backtracks));
            row("keyframe solves", std::to_string(m.keyframeSolves));
            row("planner iterations", std::to_string(m.plannerIterations));
            for (std::size_t r = 0; r < m.busyFraction.size() && r < problem.robots.size(); ++r)
                row("busy " + problem.robots[r].name, num(100.0 * m.busyFraction[r], 1) + " %");
            return s + "</table>";
        }
    }  // namespace

    std::string scheduleSvg(const Problem &problem, const Plan &plan)
    {
        checkTasks(problem, plan);
        double span = plan.endTime();
        for (const TaskRecord &task : plan.tasks)
            span = std::max(span, task.end);
        span = std::max(span, plan.metrics.makespan);
        if (!(span > 0.0))
            span = 1.0;

        // A robot on standby says so in its lane (its lane stays empty unless the team needed it).
        const auto laneLabel = [&](std::size_t r) {
            return problem.robots[r].name + (problem.robots[r].standby ? " (standby)" : "");
        };
        std::size_t longestName = 4;
        for (std::size_t r = 0; r < problem.robots.size(); ++r)
            longestName = std::max(longestName, laneLabel(r).size());
        const double width = 960.0;
        const double x0 = std::clamp(16.0 + 7.0 * static_cast<double>(longestName), 60.0, 240.0);
        const double right = 24.0;
        const double scale = (width - x0 - right) / span;
        const double laneHeight = 30.0;
        const double top = 40.0;
        const double bottom = top + laneHeight * static_cast<double>(problem.robots.size());
        const double height = bottom + 44.0;
        const auto x = [&](double t) { return x0 + scale * t; };
        const auto laneMid = [&](std::size_t r) { return top + laneHeight * (static_cast<double>(r) + 0.5); };

        std::string s;
        s += "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"stamp-schedule\" width=\"" + num(width) +
             "\" height=\"" + num(height) + "\" viewBox=\"0 0 " + num(width) + " " + num(height) +
             "\" font-family=\"sans-serif\" font-size=\"11\" data-x0=\"" + num(x0) + "\" data-scale=\"" +
             num(scale, 6) + "\" data-top=\"" + num(top) + "\" data-bottom=\"" + num(bottom) + "\" data-span=\"" +
             num(span) + "\">\n";
        s += "<title>Schedule of " + xmlEscape(problem.name.empty() ? "the plan" : problem.name) + "</title>\n";

        // Legend.
        {
            double lx = x0;
            const auto entry = [&](const char *label, const char *fill, const char *cls) {
                s += "<g class=\"legend " + std::string(cls) + "\"><rect x=\"" + num(lx) +
                     "\" y=\"10\" width=\"14\" height=\"12\" fill=\"" + fill +
                     "\" stroke=\"#555\" stroke-width=\"0.5\"/><text x=\"" + num(lx + 18) + "\" y=\"20\">" + label +
                     "</text></g>\n";
                lx += 26.0 + 6.2 * static_cast<double>(std::string(label).size());
            };
            for (TaskKind kind :
                 {TaskKind::Pick, TaskKind::Place, TaskKind::HandoverGive, TaskKind::HandoverTake, TaskKind::Retract})
            {
                const KindStyle style = kindStyle(kind);
                entry(style.label, style.colour, style.cssClass);
            }
            entry("idle / other", "#ffffff", "idle");
            s += "<g class=\"legend handover\"><line x1=\"" + num(lx) + "\" y1=\"16\" x2=\"" + num(lx + 14) +
                 "\" y2=\"16\" stroke=\"#c0392b\" stroke-width=\"2\"/><text x=\"" + num(lx + 18) +
                 "\" y=\"20\">handover link</text></g>\n";
        }

        // Lanes with labels.
        for (std::size_t r = 0; r < problem.robots.size(); ++r)
        {
            const double y = top + laneHeight * static_cast<double>(r);
            s += "<rect class=\"lane\" data-robot=\"" + std::to_string(r) + "\" x=\"" + num(x0) + "\" y=\"" + num(y) +
                 "\" width=\"" + num(width - x0 - right) + "\" height=\"" + num(laneHeight) + "\" fill=\"" +
                 (r % 2 ? "#f7f7f7" : "#ffffff") + "\" stroke=\"#ddd\" stroke-width=\"0.5\"/>\n";
            s += "<text class=\"lane-label\" x=\"" + num(x0 - 8) + "\" y=\"" + num(laneMid(r) + 4) +
                 "\" text-anchor=\"end\">" + xmlEscape(laneLabel(r)) + "</text>\n";
        }

        // Time axis.
        const double step = tickStep(span);
        s += "<g class=\"axis\"><line x1=\"" + num(x0) + "\" y1=\"" + num(bottom) + "\" x2=\"" + num(x(span)) +
             "\" y2=\"" + num(bottom) + "\" stroke=\"#333\"/>\n";
        for (int i = 0;; ++i)
        {
            const double t = step * i;
            if (t > span + 1e-9)
                break;
            s += "<line class=\"tick\" x1=\"" + num(x(t)) + "\" y1=\"" + num(top) + "\" x2=\"" + num(x(t)) +
                 "\" y2=\"" + num(bottom + 5) + "\" stroke=\"#333\" stroke-opacity=\"0.15\"/>";
            s += "<text x=\"" + num(x(t)) + "\" y=\"" + num(bottom + 17) + "\" text-anchor=\"middle\">" +
                 num(t, step < 1.0 ? 1 : 0) + "</text>\n";
        }
        s += "<text x=\"" + num(x0 + 0.5 * (width - x0 - right)) + "\" y=\"" + num(bottom + 35) +
             "\" text-anchor=\"middle\">time [s]</text></g>\n";

        // Task bars: the motion towards each mode switch, from start to end.
        for (const TaskRecord &task : plan.tasks)
        {
            const double bx = x(std::max(0.0, task.start));
            const double bw = std::max(1.0, x(task.end) - bx);
            const double by = top + laneHeight * static_cast<double>(task.robot) + 5.0;
            const double bh = laneHeight - 10.0;
            const std::string &partName = problem.building.parts[task.part].name;
            const KindStyle style = kindStyle(task.kind);
            s += "<rect class=\"task " + std::string(style.cssClass) + "\" data-robot=\"" + std::to_string(task.robot) +
                 "\" data-part=\"" + std::to_string(task.part) + "\" x=\"" + num(bx) + "\" y=\"" + num(by) +
                 "\" width=\"" + num(bw) + "\" height=\"" + num(bh) + "\" fill=\"" + style.colour +
                 "\" stroke=\"#444\" stroke-width=\"0.5\"><title>" +
                 xmlEscape(std::string(style.label) + " " + partName + " by " + problem.robots[task.robot].name + ": " +
                           num(task.start, 2) + " - " + num(task.end, 2) + " s") +
                 "</title></rect>\n";
            // Roughly 6 px per character at font size 10.
            if (bw >= 6.0 * static_cast<double>(partName.size()) + 6.0)
                s += "<text class=\"label\" x=\"" + num(bx + 0.5 * bw) + "\" y=\"" + num(by + 0.5 * bh + 3.5) +
                     "\" font-size=\"10\" text-anchor=\"middle\" pointer-events=\"none\">" + xmlEscape(partName) +
                     "</text>\n";
        }

        // Handovers: the take of a part joined to the give of the same part closest in time.
        for (const TaskRecord &take : plan.tasks)
        {
            if (take.kind != TaskKind::HandoverTake)
                continue;
            const TaskRecord *give = nullptr;
            for (const TaskRecord &other : plan.tasks)
                if (other.kind == TaskKind::HandoverGive && other.part == take.part && other.robot != take.robot &&
                    (!give || std::abs(other.end - take.end) < std::abs(give->end - take.end)))
                    give = &other;
            if (!give)
                continue;
            const double hx = x(take.end);
            s += "<g class=\"handover-link\"><line class=\"handover\" data-part=\"" + std::to_string(take.part) +
                 "\" x1=\"" + num(hx) + "\" y1=\"" + num(laneMid(give->robot)) + "\" x2=\"" + num(hx) + "\" y2=\"" +
                 num(laneMid(take.robot)) + "\" stroke=\"#c0392b\" stroke-width=\"2\"/>";
            for (std::size_t r : {give->robot, take.robot})
                s += "<circle cx=\"" + num(hx) + "\" cy=\"" + num(laneMid(r)) + "\" r=\"3\" fill=\"#c0392b\"/>";
            s += "<title>" +
                 xmlEscape("handover of " + problem.building.parts[take.part].name + " from " +
                           problem.robots[give->robot].name + " to " + problem.robots[take.robot].name + " at " +
                           num(take.end, 2) + " s") +
                 "</title></g>\n";
        }
        s += "</svg>\n";
        return s;
    }

    std::string reportDataJson(const Problem &problem, const Plan &plan, const ReportOptions &options)
    {
        const Playback playback = samplePlayback(problem, plan, options);
        const std::size_t n = playback.times.size();
        std::string s;
        s.reserve(1 << 20);
        s += "{\"format\":1,\"title\":" + jsonString(options.title.empty() ? "stamp: " + problem.name : options.title) +
             ",\"frameRate\":" + num(options.frameRate, 6) + ",\"endTime\":" + num(playback.endTime, 6) +
             ",\"frames\":" + std::to_string(n) + ",\"poseUnit\":" + num(kPoseUnit) + ",\"robots\":[";
        for (std::size_t r = 0; r < problem.robots.size(); ++r)
            s += (r ? "," : "") + std::string("{\"name\":") + jsonString(problem.robots[r].name) +
                 ",\"model\":" + jsonString(problem.robots[r].model ? problem.robots[r].model->name() : "") + "}";
        s += "],\"bodies\":[\n";
        for (std::size_t b = 0; b < playback.bodies.size(); ++b)
        {
            const Body &body = playback.bodies[b];
            std::vector<std::size_t> keys{0};
            if (body.samples.size() == n)
                keys = thinKeys(body.samples, playback.times, options.positionTolerance, options.angleTolerance);
            s += "{\"name\":" + jsonString(body.name) + ",\"kind\":\"" + body.kind +
                 "\",\"index\":" + std::to_string(body.index) + ",\"shapes\":" + body.shapesJson;
            if (!body.statesJson.empty())
                s += ",\"states\":" + body.statesJson;
            s += ",\"keys\":[";
            for (std::size_t i = 0; i < keys.size(); ++i)
                s += (i ? "," : "") + std::to_string(keys[i]);
            // Integers in units of 1e-4 (m, quaternion components), each the difference to the
            // previous key's: moving bodies change little from key to key, so most numbers have
            // two or three digits (about half the size of plain decimals).
            s += "],\"poses\":[";
            long long previous[7] = {0, 0, 0, 0, 0, 0, 0};
            for (std::size_t i = 0; i < keys.size(); ++i)
            {
                const Pose &pose = body.samples[keys[i]];
                const double values[7] = {pose.p.x(), pose.p.y(), pose.p.z(), pose.q.x(),
                                          pose.q.y(), pose.q.z(), pose.q.w()};
                for (int j = 0; j < 7; ++j)
                {
                    const long long v = std::llround(values[j] / kPoseUnit);
                    if (i || j)
                        s += ',';
                    s += std::to_string(v - previous[j]);
                    previous[j] = v;
                }
            }
            s += "]}";
            s += b + 1 < playback.bodies.size() ? ",\n" : "\n";
        }
        s += "]}";
        return s;
    }

    bool reportAvailable()
    {
        return report_assets::haveThree;
    }

    std::string reportThreeVersion()
    {
        return report_assets::threeVersion;
    }

    std::string reportHtml(const Problem &problem, const Plan &plan, const ReportOptions &options)
    {
        if (!report_assets::haveThree)
            throw std::runtime_error(std::string("built without three.js: ") + report_assets::threeVersion +
                                     " (reconfigure with npm and the npm registry reachable to enable report.html)");
        const std::string title = options.title.empty() ? "stamp: " + problem.name : options.title;
        const std::string data = reportDataJson(problem, plan, options);
        const std::string svg = scheduleSvg(problem, plan);
        const std::string page(report_assets::pageTemplate, report_assets::pageTemplateSize);

        // One pass over the template, so nothing inserted is ever scanned for placeholders.
        const auto value = [&](const std::string &name) -> std::string {
            if (name == "TITLE")
                return xmlEscape(title);
            if (name == "THREE_VERSION")
                return xmlEscape(report_assets::threeVersion);
            if (name == "END_TIME")
                return num(std::max(plan.endTime(), 0.0), 6);
            if (name == "METRICS")
                return metricsHtml(problem, plan);
            if (name == "SCHEDULE")
                return svg;
            if (name == "DATA")
                return data;
            if (name == "THREE")
                return scriptSafe(report_assets::threeModule, report_assets::threeModuleSize, "three.js");
            if (name == "ORBIT")
                return scriptSafe(report_assets::orbitControls, report_assets::orbitControlsSize, "OrbitControls");
            if (name == "APP")
                return scriptSafe(report_assets::pageScript, report_assets::pageScriptSize, "page script");
            throw std::logic_error("report template: unknown placeholder {{" + name + "}}");
        };
        std::string out;
        out.reserve(page.size() + data.size() + svg.size() + report_assets::threeModuleSize +
                    report_assets::orbitControlsSize + report_assets::pageScriptSize + 4096);
        std::size_t pos = 0;
        while (true)
        {
            const std::size_t open = page.find("{{", pos);
            if (open == std::string::npos)
                break;
            const std::size_t close = page.find("}}", open + 2);
            if (close == std::string::npos)
                break;
            out.append(page, pos, open - pos);
            out += value(page.substr(open + 2, close - open - 2));
            pos = close + 2;
        }
        out.append(page, pos, std::string::npos);
        return out;
    }
}  // namespace stamp::tamp
