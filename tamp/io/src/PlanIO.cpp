// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tamp/PlanIO.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>

#ifndef STAMP_VERSION
#define STAMP_VERSION "unknown"
#endif

namespace stamp::tamp
{
    namespace
    {
        using ojson = nlohmann::ordered_json;
        using json = nlohmann::json;

        double finiteOr(double v, double fallback)
        {
            return std::isfinite(v) ? v : fallback;
        }

        // ---- writing ----------------------------------------------------------------------------

        ojson vec(const Eigen::Ref<const Eigen::VectorXd> &v)
        {
            ojson a = ojson::array();
            for (Eigen::Index i = 0; i < v.size(); ++i)
                a.push_back(v[i]);
            return a;
        }

        /** Position limits: JSON has no infinity, so an unbounded side (a continuous joint, the
            x / y of an unbounded planar joint) is written as null, and read back as -inf in
            "lower" and +inf in "upper" (docs/plan_format.md). */
        ojson limits(const Eigen::Ref<const Eigen::VectorXd> &v)
        {
            ojson a = ojson::array();
            for (Eigen::Index i = 0; i < v.size(); ++i)
                a.push_back(std::isfinite(v[i]) ? ojson(v[i]) : ojson(nullptr));
            return a;
        }

        /** Position, quaternion [x, y, z, w] for viewers, and the rotation matrix (row-major) that
            readers use: a quaternion does not survive matrix -> quaternion -> matrix bit for bit,
            the matrix does, so a plan read back and written again gives the same text. */
        ojson pose(const Eigen::Isometry3d &X)
        {
            const Eigen::Matrix3d R = X.linear();
            const Eigen::Quaterniond q(R);
            ojson rotation = ojson::array();
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c)
                    rotation.push_back(R(r, c));
            ojson j;
            j["position"] = vec(X.translation());
            j["quaternion"] = {q.x(), q.y(), q.z(), q.w()};
            j["rotation"] = rotation;
            return j;
        }

        ojson shape(const scene::Shape &s)
        {
            ojson j;
            switch (s.type)
            {
                case scene::Shape::Type::Box:
                    j["type"] = "box";
                    j["size"] = vec(s.size);
                    break;
                case scene::Shape::Type::Cylinder:
                    j["type"] = "cylinder";
                    j["radius"] = s.radius;
                    j["length"] = s.length;
                    break;
                case scene::Shape::Type::Sphere:
                    j["type"] = "sphere";
                    j["radius"] = s.radius;
                    break;
                case scene::Shape::Type::Capsule:
                    j["type"] = "capsule";
                    j["radius"] = s.radius;
                    j["length"] = s.length;
                    break;
                case scene::Shape::Type::Mesh:
                    j["type"] = "mesh";
                    j["path"] = s.meshPath;
                    j["scale"] = vec(s.scale);
                    break;
            }
            return j;
        }

        /** The model's name in resources/robots (its URDF file stem). */
        std::string modelName(const scene::RobotModel &model)
        {
            return std::filesystem::path(model.sourcePath()).stem().string();
        }

        /** FNV-1a (64 bit) over the robot's URDF and sidecar bytes: a plan is only re-checked
            against the robot it was made for (an edited model changes the collision geometry
            without changing anything else the file records). */
        std::string modelDigest(const scene::RobotModel &model)
        {
            std::uint64_t h = 14695981039346656037ull;
            for (const std::string &path : {model.sourcePath(), model.sidecarPath()})
            {
                if (path.empty())
                    continue;
                std::ifstream f(path, std::ios::binary);
                char c;
                while (f.get(c))
                {
                    h ^= static_cast<unsigned char>(c);
                    h *= 1099511628211ull;
                }
                h ^= 0xff;  // separates the files
                h *= 1099511628211ull;
            }
            char buf[32];
            std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
            return buf;
        }

        ojson problemJson(const Problem &problem)
        {
            ojson j;
            j["name"] = problem.name;
            j["ground"] = problem.ground;
            j["contact_skin"] = problem.contactSkin;
            ojson robots = ojson::array();
            for (const RobotSetup &r : problem.robots)
            {
                ojson o;
                o["name"] = r.name;
                o["model"] = modelName(*r.model);
                o["urdf"] = r.model->sourcePath();
                o["model_digest"] = modelDigest(*r.model);
                o["base"] = pose(r.X_world_base);
                o["end_effector"] = r.endEffectorName();
                ojson names = ojson::array();
                for (const std::string &n : r.model->variableNames())
                    names.push_back(r.name + "/" + n);
                o["joint_names"] = names;
                o["initial"] = vec(r.initialConfiguration());
                o["lower"] = limits(r.model->lowerLimits());
                o["upper"] = limits(r.model->upperLimits());
                o["velocity"] = vec(r.model->velocityLimits());
                if (r.standby)
                    o["standby"] = true;
                robots.push_back(o);
            }
            j["robots"] = robots;
            ojson parts = ojson::array();
            for (const Part &p : problem.building.parts)
            {
                ojson o;
                o["name"] = p.name;
                o["id"] = p.id;
                o["shape"] = shape(p.shape);
                o["start"] = pose(p.X_world_start);
                o["goal"] = pose(p.X_world_goal);
                parts.push_back(o);
            }
            ojson building;
            building["name"] = problem.building.name;
            building["parts"] = parts;
            if (problem.building.edges)
            {
                ojson edges = ojson::array();
                for (const AssemblyEdge &e : *problem.building.edges)
                    edges.push_back(
                        {problem.building.parts.at(e.first).name, problem.building.parts.at(e.second).name});
                building["edges"] = edges;
            }
            j["building"] = building;
            ojson statics = ojson::array();
            for (const StaticBody &s : problem.statics)
            {
                ojson o;
                o["name"] = s.name;
                o["pose"] = pose(s.X_world_body);
                ojson shapes = ojson::array();
                for (const scene::PlacedShape &ps : s.shapes)
                {
                    ojson sh;
                    sh["shape"] = shape(ps.shape);
                    sh["pose"] = pose(ps.X_parent_shape);
                    shapes.push_back(sh);
                }
                o["shapes"] = shapes;
                statics.push_back(o);
            }
            j["statics"] = statics;
            return j;
        }

        std::string robotName(const Problem &problem, std::size_t r)
        {
            return r < problem.robots.size() ? problem.robots[r].name : "#" + std::to_string(r);
        }
        std::string partName(const Problem &problem, std::size_t p)
        {
            return p < problem.building.parts.size() ? problem.building.parts[p].name : "#" + std::to_string(p);
        }

        ojson planJson(const Problem &problem, const Plan &plan, const RunInfo &run, const PlanVerdict *verdict)
        {
            ojson j;
            j["format"] = "stamp-plan";
            j["version"] = kPlanFormatVersion;
            ojson runJson;
            runJson["stamp_version"] = run.version;
            runJson["scene"] = run.scene;
            runJson["method"] = run.method;
            runJson["seed"] = run.seed;
            ojson options = ojson::object();
            for (const auto &[key, value] : run.options)
                std::visit([&, k = key](const auto &v) { options[k] = v; }, value);
            runJson["options"] = options;
            if (verdict)
            {
                runJson["status"] = verdict->status;
                runJson["message"] = verdict->message;
            }
            j["run"] = runJson;
            j["problem"] = problemJson(problem);

            ojson robots = ojson::array();
            for (std::size_t r = 0; r < plan.robotTrajectories.size(); ++r)
            {
                const scene::Trajectory &t = plan.robotTrajectories[r];
                ojson o;
                o["name"] = robotName(problem, r);
                ojson names = ojson::array();
                if (r < problem.robots.size())
                    for (const std::string &n : problem.robots[r].model->variableNames())
                        names.push_back(problem.robots[r].name + "/" + n);
                o["joint_names"] = names;
                ojson points = ojson::array();
                for (std::size_t k = 0; k < t.times.size() && k < t.positions.size(); ++k)
                {
                    ojson p;
                    p["t"] = t.times[k];
                    p["positions"] = vec(t.positions[k]);
                    points.push_back(p);
                }
                o["points"] = points;
                robots.push_back(o);
            }
            j["robots"] = robots;

            ojson parts = ojson::array();
            for (std::size_t p = 0; p < plan.partPhases.size(); ++p)
            {
                ojson o;
                o["name"] = partName(problem, p);
                ojson phases = ojson::array();
                for (const scene::PartPhase &ph : plan.partPhases[p])
                {
                    ojson f;
                    // The first phase holds from the beginning (the timeline says -inf).
                    f["start"] = finiteOr(ph.start, 0.0);
                    if (ph.mode == scene::PartPhase::Mode::Resting)
                    {
                        f["mode"] = "resting";
                        f["pose"] = pose(ph.X_world_part);
                    }
                    else
                    {
                        f["mode"] = "carried";
                        f["robot"] = robotName(problem, ph.robot);
                        f["X_ee_part"] = pose(ph.X_ee_part);
                    }
                    phases.push_back(f);
                }
                o["phases"] = phases;
                parts.push_back(o);
            }
            j["parts"] = parts;

            ojson schedule = ojson::array();
            for (const TaskRecord &t : plan.tasks)
            {
                ojson o;
                o["robot"] = robotName(problem, t.robot);
                o["part"] = partName(problem, t.part);
                o["kind"] = scene::toString(t.kind);
                o["start"] = t.start;
                o["end"] = t.end;
                schedule.push_back(o);
            }
            j["schedule"] = schedule;
            ojson order = ojson::array();
            for (std::size_t p : plan.placementOrder)
                order.push_back(partName(problem, p));
            j["placement_order"] = order;

            const PlanMetrics &m = plan.metrics;
            ojson metrics;
            metrics["makespan"] = m.makespan;
            metrics["compute_seconds"] = {{"keyframes", m.keyframeSeconds},
                                          {"path_planning", m.pathPlanningSeconds},
                                          {"postprocessing", m.postprocessSeconds},
                                          {"validation", m.validationSeconds},
                                          {"total", m.totalSeconds},
                                          {"cpu", m.cpuSeconds}};
            metrics["threads"] = m.threads;
            ojson busy = ojson::object();
            for (std::size_t r = 0; r < m.busyFraction.size(); ++r)
                busy[robotName(problem, r)] = m.busyFraction[r];
            metrics["busy_fraction"] = busy;
            metrics["counts"] = {{"subproblems_tried", m.subproblemsTried},
                                 {"subproblems_infeasible", m.subproblemsInfeasible},
                                 {"subproblems_revisited", m.subproblemsRevisited},
                                 {"backtracks", m.backtracks},
                                 {"keyframe_solves", m.keyframeSolves},
                                 {"planner_iterations", m.plannerIterations},
                                 {"tasks", plan.tasks.size()},
                                 {"parts_placed", plan.placementOrder.size()}};
            j["metrics"] = metrics;

            if (verdict)
            {
                ojson v;
                v["ok"] = verdict->validation.ok;
                v["summary"] = verdict->validation.summary();
                ojson violations = ojson::array();
                for (const Violation &x : verdict->validation.violations)
                    violations.push_back({{"kind", toString(x.kind)},
                                          {"time", x.time},
                                          {"subject_a", x.subjectA},
                                          {"subject_b", x.subjectB},
                                          {"value", finiteOr(x.value, 0.0)},
                                          {"limit", finiteOr(x.limit, 0.0)},
                                          {"message", x.message}});
                v["violations"] = violations;
                j["validation"] = v;
            }
            return j;
        }

        bool isPrimitive(const ojson &j)
        {
            return !j.is_structured();
        }
        bool isPrimitiveArray(const ojson &j)
        {
            return j.is_array() && std::all_of(j.begin(), j.end(), [](const ojson &e) { return isPrimitive(e); });
        }
        /** One line for number lists and small records (a trajectory point, a pose, a task);
            everything else is indented, so the file reads and diffs line by line. */
        bool inlined(const ojson &j)
        {
            if (isPrimitive(j) || isPrimitiveArray(j))
                return true;
            if (j.is_object())
                return std::all_of(j.begin(), j.end(),
                                   [](const ojson &v) { return isPrimitive(v) || isPrimitiveArray(v); });
            return false;
        }

        /** One line with a space after every ',' and ':' (nlohmann's compact form has none). */
        void emitInline(std::ostream &out, const ojson &j)
        {
            if (j.is_array())
            {
                out << "[";
                for (std::size_t i = 0; i < j.size(); ++i)
                {
                    out << (i ? ", " : "");
                    emitInline(out, j[i]);
                }
                out << "]";
            }
            else if (j.is_object())
            {
                out << "{";
                bool first = true;
                for (auto it = j.begin(); it != j.end(); ++it, first = false)
                {
                    out << (first ? "" : ", ") << ojson(it.key()).dump() << ": ";
                    emitInline(out, it.value());
                }
                out << "}";
            }
            else
                out << j.dump(-1, ' ', false, ojson::error_handler_t::replace);
        }

        void emit(std::ostream &out, const ojson &j, int depth)
        {
            if (j.empty() || inlined(j))
            {
                emitInline(out, j);
                return;
            }
            const std::string pad(static_cast<std::size_t>(2 * (depth + 1)), ' ');
            const std::string closePad(static_cast<std::size_t>(2 * depth), ' ');
            if (j.is_array())
            {
                out << "[\n";
                for (std::size_t i = 0; i < j.size(); ++i)
                {
                    out << pad;
                    emit(out, j[i], depth + 1);
                    out << (i + 1 < j.size() ? ",\n" : "\n");
                }
                out << closePad << "]";
                return;
            }
            out << "{\n";
            std::size_t i = 0;
            for (auto it = j.begin(); it != j.end(); ++it, ++i)
            {
                out << pad << ojson(it.key()).dump() << ": ";
                emit(out, it.value(), depth + 1);
                out << (i + 1 < j.size() ? ",\n" : "\n");
            }
            out << closePad << "}";
        }

        void writeJson(std::ostream &out, const ojson &j)
        {
            emit(out, j, 0);
            out << "\n";
            out.flush();
            if (!out)
                throw std::runtime_error("writing plan.json failed");
        }

        // ---- reading ----------------------------------------------------------------------------

        class Reader
        {
        public:
            explicit Reader(std::string file) : file_(std::move(file)) {}

            [[noreturn]] void fail(const std::string &pointer, const std::string &reason) const
            {
                throw PlanFileError(file_, pointer, reason);
            }

            const json &at(const json &j, const std::string &ptr, const char *key) const
            {
                if (!j.is_object())
                    fail(ptr, "expected an object");
                auto it = j.find(key);
                if (it == j.end())
                    fail(ptr, std::string("missing key '") + key + "'");
                return *it;
            }
            static std::string sub(const std::string &ptr, const std::string &key) { return ptr + "/" + key; }
            static std::string sub(const std::string &ptr, std::size_t i) { return ptr + "/" + std::to_string(i); }

            const json &array(const json &j, const std::string &ptr, const char *key) const
            {
                const json &a = at(j, ptr, key);
                if (!a.is_array())
                    fail(sub(ptr, key), "expected an array");
                return a;
            }
            double number(const json &j, const std::string &ptr, const char *key) const
            {
                return number(at(j, ptr, key), sub(ptr, key));
            }
            double number(const json &v, const std::string &ptr) const
            {
                if (!v.is_number())
                    fail(ptr, "expected a number");
                const double d = v.get<double>();
                if (!std::isfinite(d))
                    fail(ptr, "expected a finite number");
                return d;
            }
            long integer(const json &j, const std::string &ptr, const char *key) const
            {
                const json &v = at(j, ptr, key);
                if (!v.is_number_integer())
                    fail(sub(ptr, key), "expected a whole number");
                return v.get<long>();
            }
            std::string string(const json &j, const std::string &ptr, const char *key) const
            {
                const json &v = at(j, ptr, key);
                if (!v.is_string())
                    fail(sub(ptr, key), "expected a string");
                std::string s = v.get<std::string>();
                // "\u0000" would cut names short in C strings and end up in messages and outputs.
                if (s.find('\0') != std::string::npos)
                    fail(sub(ptr, key), "holds a NUL byte");
                return s;
            }
            bool boolean(const json &j, const std::string &ptr, const char *key) const
            {
                const json &v = at(j, ptr, key);
                if (!v.is_boolean())
                    fail(sub(ptr, key), "expected true or false");
                return v.get<bool>();
            }
            Eigen::VectorXd vector(const json &v, const std::string &ptr, long n = -1) const
            {
                if (!v.is_array() || (n >= 0 && static_cast<long>(v.size()) != n))
                    fail(ptr, n >= 0 ? "expected an array of " + std::to_string(n) + " numbers"
                                     : "expected an array of numbers");
                Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
                for (std::size_t i = 0; i < v.size(); ++i)
                    out[static_cast<Eigen::Index>(i)] = number(v[i], sub(ptr, i));
                return out;
            }
            /** Position limits: numbers, or null for the unbounded side (\a unbounded, -inf for
                lower limits and +inf for upper limits). */
            Eigen::VectorXd limits(const json &v, const std::string &ptr, long n, double unbounded) const
            {
                if (!v.is_array() || static_cast<long>(v.size()) != n)
                    fail(ptr, "expected an array of " + std::to_string(n) + " numbers (null: unbounded)");
                Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
                for (std::size_t i = 0; i < v.size(); ++i)
                    out[static_cast<Eigen::Index>(i)] = v[i].is_null() ? unbounded : number(v[i], sub(ptr, i));
                return out;
            }
            Eigen::Isometry3d pose(const json &v, const std::string &ptr) const
            {
                Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
                X.translation() = vector(at(v, ptr, "position"), sub(ptr, "position"), 3);
                if (v.contains("rotation"))
                {
                    const Eigen::VectorXd r = vector(v["rotation"], sub(ptr, "rotation"), 9);
                    Eigen::Matrix3d R;
                    for (int i = 0; i < 3; ++i)
                        for (int k = 0; k < 3; ++k)
                            R(i, k) = r[3 * i + k];
                    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
                        R.determinant() < 0.0)
                        fail(sub(ptr, "rotation"), "not a rotation matrix");
                    X.linear() = R;
                }
                else
                {
                    const Eigen::VectorXd q = vector(at(v, ptr, "quaternion"), sub(ptr, "quaternion"), 4);
                    if (q.norm() < 1e-9)
                        fail(sub(ptr, "quaternion"), "zero quaternion");
                    X.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
                }
                return X;
            }
            scene::Shape shape(const json &v, const std::string &ptr) const
            {
                const std::string type = string(v, ptr, "type");
                if (type == "box")
                    return scene::Shape::box(vector(at(v, ptr, "size"), sub(ptr, "size"), 3));
                if (type == "cylinder")
                    return scene::Shape::cylinder(number(v, ptr, "radius"), number(v, ptr, "length"));
                if (type == "sphere")
                    return scene::Shape::sphere(number(v, ptr, "radius"));
                if (type == "capsule")
                    return scene::Shape::capsule(number(v, ptr, "radius"), number(v, ptr, "length"));
                if (type == "mesh")
                    return scene::Shape::mesh(string(v, ptr, "path"),
                                              vector(at(v, ptr, "scale"), sub(ptr, "scale"), 3));
                fail(sub(ptr, "type"), "unknown shape type '" + type + "' (box, cylinder, sphere, capsule, mesh)");
            }
            const std::string &file() const { return file_; }

        private:
            std::string file_;
        };

        /** The robot's model: resources/robots/<model>.urdf, else the recorded URDF path; the
            recorded position limits applied when they differ (a scene may narrow them). */
        RobotSetup readRobot(const Reader &in, const json &o, const std::string &ptr)
        {
            const std::string name = in.string(o, ptr, "name");
            const std::string model = in.string(o, ptr, "model");
            RobotSetup robot;
            std::string urdf;
            if (o.contains("urdf") && o["urdf"].is_string())
                urdf = o["urdf"].get<std::string>();
            // The recorded file first (a user's own robot, or one found through --robot-path),
            // else the resource of that name (a plan moved to another machine); the digest below
            // then says whether it is the model the plan was made with.
            std::error_code ec;
            try
            {
                if (!urdf.empty() && std::filesystem::is_regular_file(urdf, ec))
                {
                    robot = makeRobotFromFile(name, urdf);
                }
                else
                {
                    if (findRobotType(model).empty())
                        in.fail(Reader::sub(ptr, "model"), "cannot load robot model '" + model + "': not in " +
                                                               resourceDirectory() + "/robots, and its URDF '" + urdf +
                                                               "' is gone");
                    robot = makeRobot(name, model);
                }
            }
            catch (const PlanFileError &)
            {
                throw;
            }
            catch (const std::exception &e)
            {
                in.fail(Reader::sub(ptr, "model"), std::string("cannot load robot model '") + model + "': " + e.what());
            }
            if (o.contains("model_digest"))
            {
                const std::string digest = in.string(o, ptr, "model_digest");
                if (digest != modelDigest(*robot.model))
                    in.fail(Reader::sub(ptr, "model_digest"),
                            "robot model '" + model + "' (" + robot.model->sourcePath() +
                                " and its sidecar) differs from the one the plan was made with");
            }
            robot.X_world_base = in.pose(in.at(o, ptr, "base"), Reader::sub(ptr, "base"));
            robot.endEffector = in.string(o, ptr, "end_effector");
            if (!robot.model->findEndEffector(robot.endEffector))
                in.fail(Reader::sub(ptr, "end_effector"),
                        "model '" + model + "' has no end effector '" + robot.endEffector + "'");
            const long dof = robot.model->dof();
            robot.q_initial = in.vector(in.at(o, ptr, "initial"), Reader::sub(ptr, "initial"), dof);
            if (o.contains("standby"))
                robot.standby = in.boolean(o, ptr, "standby");
            if (o.contains("joint_names"))
            {
                const json &names = in.array(o, ptr, "joint_names");
                const std::vector<std::string> expected = robot.model->variableNames();
                if (static_cast<long>(names.size()) != dof)
                    in.fail(Reader::sub(ptr, "joint_names"),
                            "model '" + model + "' has " + std::to_string(dof) + " joints");
                for (std::size_t k = 0; k < names.size(); ++k)
                    if (names[k] != name + "/" + expected[k])
                        in.fail(Reader::sub(Reader::sub(ptr, "joint_names"), k),
                                "expected '" + name + "/" + expected[k] + "' (the model's joint order)");
            }
            if (o.contains("velocity"))
            {
                const Eigen::VectorXd v = in.vector(o["velocity"], Reader::sub(ptr, "velocity"), dof);
                if (v != robot.model->velocityLimits())
                    in.fail(Reader::sub(ptr, "velocity"), "the velocity limits differ from model '" + model +
                                                              "' of this build (a different robot model)");
            }
            if (o.contains("lower") || o.contains("upper"))
            {
                constexpr double kInf = std::numeric_limits<double>::infinity();
                const Eigen::VectorXd lo = in.limits(in.at(o, ptr, "lower"), Reader::sub(ptr, "lower"), dof, -kInf);
                const Eigen::VectorXd hi = in.limits(in.at(o, ptr, "upper"), Reader::sub(ptr, "upper"), dof, kInf);
                if (lo != robot.model->lowerLimits() || hi != robot.model->upperLimits())
                {
                    auto copy = std::make_shared<scene::RobotModel>(*robot.model);
                    const std::vector<std::string> names = copy->variableNames();
                    for (long k = 0; k < dof; ++k)
                    {
                        if (!(lo[k] <= hi[k]))
                            in.fail(Reader::sub(Reader::sub(ptr, "lower"), static_cast<std::size_t>(k)),
                                    "lower limit above the upper limit");
                        copy->setPositionLimits(names[static_cast<std::size_t>(k)], lo[k], hi[k]);
                    }
                    robot.model = copy;
                }
            }
            return robot;
        }

        Problem readProblem(const Reader &in, const json &j)
        {
            const std::string ptr = "/problem";
            Problem problem;
            problem.name = in.string(j, ptr, "name");
            problem.ground = in.boolean(j, ptr, "ground");
            problem.contactSkin = in.number(j, ptr, "contact_skin");
            const json &robots = in.array(j, ptr, "robots");
            for (std::size_t r = 0; r < robots.size(); ++r)
                problem.robots.push_back(readRobot(in, robots[r], Reader::sub(Reader::sub(ptr, "robots"), r)));
            const json &building = in.at(j, ptr, "building");
            const std::string bptr = Reader::sub(ptr, "building");
            problem.building.name = in.string(building, bptr, "name");
            const json &parts = in.array(building, bptr, "parts");
            for (std::size_t p = 0; p < parts.size(); ++p)
            {
                const std::string pp = Reader::sub(Reader::sub(bptr, "parts"), p);
                Part part;
                part.name = in.string(parts[p], pp, "name");
                const long id = parts[p].contains("id") ? in.integer(parts[p], pp, "id") : static_cast<long>(p);
                // A part's id is its index (the assembly graph and the validator rely on it; an
                // edited id made the validator throw, found by fuzz/fuzz_plan_reader).
                if (id != static_cast<long>(p))
                    in.fail(Reader::sub(pp, "id"), "expected " + std::to_string(p) + " (a part's id is its index)");
                part.id = static_cast<std::size_t>(id);
                part.shape = in.shape(in.at(parts[p], pp, "shape"), Reader::sub(pp, "shape"));
                part.X_world_start = in.pose(in.at(parts[p], pp, "start"), Reader::sub(pp, "start"));
                part.X_world_goal = in.pose(in.at(parts[p], pp, "goal"), Reader::sub(pp, "goal"));
                problem.building.parts.push_back(part);
            }
            if (building.contains("edges"))
            {
                const json &edges = in.array(building, bptr, "edges");
                std::vector<AssemblyEdge> out;
                for (std::size_t e = 0; e < edges.size(); ++e)
                {
                    const std::string ep = Reader::sub(Reader::sub(bptr, "edges"), e);
                    if (!edges[e].is_array() || edges[e].size() != 2 || !edges[e][0].is_string() ||
                        !edges[e][1].is_string())
                        in.fail(ep, "expected a pair of part names");
                    const int a = problem.findPart(edges[e][0].get<std::string>());
                    const int b = problem.findPart(edges[e][1].get<std::string>());
                    if (a < 0 || b < 0)
                        in.fail(ep, "names an unknown part");
                    out.emplace_back(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
                }
                problem.building.edges = out;
            }
            const json &statics = in.array(j, ptr, "statics");
            for (std::size_t s = 0; s < statics.size(); ++s)
            {
                const std::string sp = Reader::sub(Reader::sub(ptr, "statics"), s);
                StaticBody body;
                body.name = in.string(statics[s], sp, "name");
                body.X_world_body = in.pose(in.at(statics[s], sp, "pose"), Reader::sub(sp, "pose"));
                const json &shapes = in.array(statics[s], sp, "shapes");
                for (std::size_t k = 0; k < shapes.size(); ++k)
                {
                    const std::string kp = Reader::sub(Reader::sub(sp, "shapes"), k);
                    scene::PlacedShape ps;
                    ps.shape = in.shape(in.at(shapes[k], kp, "shape"), Reader::sub(kp, "shape"));
                    ps.X_parent_shape = in.pose(in.at(shapes[k], kp, "pose"), Reader::sub(kp, "pose"));
                    body.shapes.push_back(ps);
                }
                problem.statics.push_back(body);
            }
            return problem;
        }

        scene::TaskKind taskKind(const Reader &in, const std::string &s, const std::string &ptr)
        {
            using K = scene::TaskKind;
            for (K k : {K::Pick, K::Place, K::Retract, K::HandoverGive, K::HandoverTake})
                if (s == scene::toString(k))
                    return k;
            in.fail(ptr, "unknown task kind '" + s + "' (pick, place, retract, handover_give, handover_take)");
        }

        Plan readPlan(const Reader &in, const json &j, const Problem &problem)
        {
            Plan plan;
            auto robotIndex = [&](const std::string &name, const std::string &ptr) {
                const int r = problem.findRobot(name);
                if (r < 0)
                    in.fail(ptr, "no robot named '" + name + "' in /problem/robots");
                return static_cast<std::size_t>(r);
            };
            auto partIndex = [&](const std::string &name, const std::string &ptr) {
                const int p = problem.findPart(name);
                if (p < 0)
                    in.fail(ptr, "no part named '" + name + "' in /problem/building/parts");
                return static_cast<std::size_t>(p);
            };

            const json &robots = in.array(j, "", "robots");
            if (robots.size() != problem.robots.size())
                in.fail("/robots", std::to_string(robots.size()) + " trajectories for " +
                                       std::to_string(problem.robots.size()) + " robots");
            for (std::size_t r = 0; r < robots.size(); ++r)
            {
                const std::string rp = Reader::sub("/robots", r);
                if (in.string(robots[r], rp, "name") != problem.robots[r].name)
                    in.fail(Reader::sub(rp, "name"),
                            "expected '" + problem.robots[r].name + "' (the order of /problem/robots)");
                const long dof = problem.robots[r].model->dof();
                const json &points = in.array(robots[r], rp, "points");
                scene::Trajectory t;
                for (std::size_t k = 0; k < points.size(); ++k)
                {
                    const std::string kp = Reader::sub(Reader::sub(rp, "points"), k);
                    t.times.push_back(in.number(points[k], kp, "t"));
                    t.positions.push_back(
                        in.vector(in.at(points[k], kp, "positions"), Reader::sub(kp, "positions"), dof));
                }
                plan.robotTrajectories.push_back(std::move(t));
            }

            const json &parts = in.array(j, "", "parts");
            if (parts.size() != problem.building.parts.size())
                in.fail("/parts", std::to_string(parts.size()) + " part timelines for " +
                                      std::to_string(problem.building.parts.size()) + " parts");
            for (std::size_t p = 0; p < parts.size(); ++p)
            {
                const std::string pp = Reader::sub("/parts", p);
                if (in.string(parts[p], pp, "name") != problem.building.parts[p].name)
                    in.fail(Reader::sub(pp, "name"),
                            "expected '" + problem.building.parts[p].name + "' (the order of /problem/building/parts)");
                const json &phases = in.array(parts[p], pp, "phases");
                std::vector<scene::PartPhase> out;
                for (std::size_t k = 0; k < phases.size(); ++k)
                {
                    const std::string kp = Reader::sub(Reader::sub(pp, "phases"), k);
                    scene::PartPhase ph;
                    ph.start = in.number(phases[k], kp, "start");
                    const std::string mode = in.string(phases[k], kp, "mode");
                    if (mode == "resting")
                    {
                        ph.mode = scene::PartPhase::Mode::Resting;
                        ph.X_world_part = in.pose(in.at(phases[k], kp, "pose"), Reader::sub(kp, "pose"));
                    }
                    else if (mode == "carried")
                    {
                        ph.mode = scene::PartPhase::Mode::Carried;
                        ph.robot = robotIndex(in.string(phases[k], kp, "robot"), Reader::sub(kp, "robot"));
                        ph.X_ee_part = in.pose(in.at(phases[k], kp, "X_ee_part"), Reader::sub(kp, "X_ee_part"));
                    }
                    else
                        in.fail(Reader::sub(kp, "mode"), "expected 'resting' or 'carried'");
                    out.push_back(ph);
                }
                plan.partPhases.push_back(std::move(out));
            }

            const json &schedule = in.array(j, "", "schedule");
            for (std::size_t k = 0; k < schedule.size(); ++k)
            {
                const std::string kp = Reader::sub("/schedule", k);
                TaskRecord t;
                t.robot = robotIndex(in.string(schedule[k], kp, "robot"), Reader::sub(kp, "robot"));
                t.part = partIndex(in.string(schedule[k], kp, "part"), Reader::sub(kp, "part"));
                t.kind = taskKind(in, in.string(schedule[k], kp, "kind"), Reader::sub(kp, "kind"));
                t.start = in.number(schedule[k], kp, "start");
                t.end = in.number(schedule[k], kp, "end");
                plan.tasks.push_back(t);
            }
            const json &order = in.array(j, "", "placement_order");
            for (std::size_t k = 0; k < order.size(); ++k)
            {
                if (!order[k].is_string())
                    in.fail(Reader::sub("/placement_order", k), "expected a part name");
                plan.placementOrder.push_back(
                    partIndex(order[k].get<std::string>(), Reader::sub("/placement_order", k)));
            }

            if (j.contains("metrics"))
            {
                const json &m = j["metrics"];
                const std::string mp = "/metrics";
                PlanMetrics &pm = plan.metrics;
                pm.makespan = in.number(m, mp, "makespan");
                const json &cs = in.at(m, mp, "compute_seconds");
                const std::string cp = Reader::sub(mp, "compute_seconds");
                pm.keyframeSeconds = in.number(cs, cp, "keyframes");
                pm.pathPlanningSeconds = in.number(cs, cp, "path_planning");
                pm.postprocessSeconds = in.number(cs, cp, "postprocessing");
                pm.validationSeconds = in.number(cs, cp, "validation");
                pm.totalSeconds = in.number(cs, cp, "total");
                // Plans written before the checks were shared among threads have neither.
                if (cs.contains("cpu"))
                    pm.cpuSeconds = in.number(cs, cp, "cpu");
                if (m.contains("threads"))
                {
                    const double threads = in.number(m, mp, "threads");
                    if (!(threads >= 1.0 && threads <= 64.0 && threads == std::floor(threads)))
                        in.fail(Reader::sub(mp, "threads"), "expected a whole number in [1, 64]");
                    pm.threads = static_cast<unsigned int>(threads);
                }
                const json &busy = in.at(m, mp, "busy_fraction");
                if (!busy.is_object())
                    in.fail(Reader::sub(mp, "busy_fraction"), "expected an object robot: fraction");
                if (!busy.empty())
                {
                    pm.busyFraction.assign(problem.robots.size(), 0.0);
                    for (auto it = busy.begin(); it != busy.end(); ++it)
                    {
                        const std::string bp = Reader::sub(Reader::sub(mp, "busy_fraction"), it.key());
                        pm.busyFraction[robotIndex(it.key(), bp)] = in.number(it.value(), bp);
                    }
                }
                const json &counts = in.at(m, mp, "counts");
                const std::string np = Reader::sub(mp, "counts");
                pm.subproblemsTried = static_cast<int>(in.integer(counts, np, "subproblems_tried"));
                pm.subproblemsInfeasible = static_cast<int>(in.integer(counts, np, "subproblems_infeasible"));
                pm.subproblemsRevisited = static_cast<int>(in.integer(counts, np, "subproblems_revisited"));
                pm.backtracks = static_cast<int>(in.integer(counts, np, "backtracks"));
                pm.keyframeSolves = in.integer(counts, np, "keyframe_solves");
                pm.plannerIterations = in.integer(counts, np, "planner_iterations");
                // "route_timed_moves" (written from 9b9a6e8, 2026-12-21, until the route-timed
                // moves were removed) is ignored like any other key this reader does not know.
            }
            return plan;
        }

        int lineOfByte(const std::string &text, std::size_t byte)
        {
            byte = std::min(byte, text.size());
            return 1 +
                   static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
        }

        std::string formatNumber(double v)
        {
            // Shortest text that reads back to the same double.
            char buffer[64];
            const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
            return std::string(buffer, result.ptr);
        }

        double sampleAt(const scene::Trajectory &t, std::size_t joint, double time, std::size_t &cursor)
        {
            const std::size_t n = t.times.size();
            if (n == 0)
                return 0.0;
            if (time <= t.times.front())
                return t.positions.front()[static_cast<Eigen::Index>(joint)];
            if (time >= t.times.back())
                return t.positions.back()[static_cast<Eigen::Index>(joint)];
            // Times only increase from row to row: walk forward from the last segment.
            while (cursor + 1 < n && t.times[cursor + 1] < time)
                ++cursor;
            const double t0 = t.times[cursor], t1 = t.times[cursor + 1];
            const double a = t1 > t0 ? (time - t0) / (t1 - t0) : 1.0;
            const Eigen::Index j = static_cast<Eigen::Index>(joint);
            return (1.0 - a) * t.positions[cursor][j] + a * t.positions[cursor + 1][j];
        }
    }  // namespace

    const char *stampVersion()
    {
        return STAMP_VERSION;
    }

    PlanFileError::PlanFileError(std::string file, std::string pointer, std::string reason, int line)
      : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                           (pointer.empty() ? std::string() : pointer + ": ") + reason)
      , file_(std::move(file))
      , pointer_(std::move(pointer))
      , reason_(std::move(reason))
    {}

    void writePlanJson(std::ostream &out, const Problem &problem, const Plan &plan, const RunInfo &run)
    {
        writeJson(out, planJson(problem, plan, run, nullptr));
    }

    void writePlanJson(std::ostream &out, const Problem &problem, const Plan &plan, const RunInfo &run,
                       const PlanVerdict &verdict)
    {
        writeJson(out, planJson(problem, plan, run, &verdict));
    }

    void writePlanJson(const std::string &path, const Problem &problem, const Plan &plan, const RunInfo &run,
                       const PlanVerdict &verdict)
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        if (!f)
            throw std::runtime_error(path + ": cannot open for writing");
        writePlanJson(f, problem, plan, run, verdict);
        f.close();
        if (!f)
            throw std::runtime_error(path + ": write failed");
    }

    PlanFile readPlanJsonString(const std::string &text, const std::string &sourceName)
    {
        json j;
        try
        {
            j = json::parse(text);
        }
        catch (const json::parse_error &e)
        {
            throw PlanFileError(sourceName, "", std::string("malformed JSON: ") + e.what(), lineOfByte(text, e.byte));
        }
        catch (const json::exception &e)
        {
            // A number too large for a double (1e999) is out_of_range, not a parse error (found
            // by fuzz/fuzz_plan_reader: it ended `stamp validate` as "failed", exit 1).
            throw PlanFileError(sourceName, "", std::string("malformed JSON: ") + e.what());
        }
        const Reader in(sourceName);
        if (!j.is_object() || !j.contains("format") || j["format"] != "stamp-plan")
            in.fail("/format", "not a stamp plan file (expected \"format\": \"stamp-plan\")");
        if (in.integer(j, "", "version") != kPlanFormatVersion)
            in.fail("/version", "unsupported version " + j["version"].dump() + " (this build reads version " +
                                    std::to_string(kPlanFormatVersion) + ")");
        PlanFile file;
        if (j.contains("run"))
        {
            const json &run = j["run"];
            if (!run.is_object())
                in.fail("/run", "expected an object");
            auto str = [&](const char *key) {
                return run.contains(key) && run[key].is_string() ? run[key].get<std::string>() : std::string();
            };
            file.run.scene = str("scene");
            file.run.method = str("method");
            file.run.version = str("stamp_version");
            file.status = str("status");
            file.message = str("message");
            if (run.contains("seed"))
            {
                if (!run["seed"].is_number_unsigned())
                    in.fail("/run/seed", "expected a whole number >= 0");
                file.run.seed = run["seed"].get<std::uint64_t>();
            }
            if (run.contains("options") && run["options"].is_object())
                for (auto it = run["options"].begin(); it != run["options"].end(); ++it)
                {
                    if (it->is_boolean())
                        file.run.options.emplace_back(it.key(), it->get<bool>());
                    else if (it->is_number_integer())
                        file.run.options.emplace_back(it.key(), it->get<std::int64_t>());
                    else if (it->is_number())
                        file.run.options.emplace_back(it.key(), it->get<double>());
                    else if (it->is_string())
                        file.run.options.emplace_back(it.key(), it->get<std::string>());
                }
        }
        file.problem = readProblem(in, in.at(j, "", "problem"));
        try
        {
            file.problem.validate();
        }
        catch (const ProblemError &e)
        {
            in.fail("/problem", e.what());
        }
        file.plan = readPlan(in, j, file.problem);
        if (j.contains("validation") && j["validation"].is_object() && j["validation"].contains("summary") &&
            j["validation"]["summary"].is_string())
            file.validationSummary = j["validation"]["summary"].get<std::string>();
        return file;
    }

    PlanFile readPlanJson(const std::string &path)
    {
        std::error_code ec;
        if (!std::filesystem::exists(path, ec))
            throw PlanFileError(path, "", "no such file");
        if (std::filesystem::is_directory(path, ec))
            throw PlanFileError(path, "", "is a directory (give the plan.json inside it)");
        if (!std::filesystem::is_regular_file(path, ec))
            throw PlanFileError(path, "", "is not a regular file (a device or a pipe)");
        std::ifstream f(path, std::ios::binary);
        if (!f)
            throw PlanFileError(path, "", "cannot open the file for reading");
        std::ostringstream s;
        s << f.rdbuf();
        return readPlanJsonString(s.str(), path);
    }

    std::vector<std::string> qualifiedJointNames(const Problem &problem)
    {
        std::vector<std::string> names;
        for (const RobotSetup &r : problem.robots)
            for (const std::string &n : r.model->variableNames())
                names.push_back(r.name + "/" + n);
        return names;
    }

    void writeTrajectoriesCsv(std::ostream &out, const Problem &problem, const Plan &plan, double step)
    {
        if (!(step > 0.0) || !std::isfinite(step))
            throw std::invalid_argument("writeTrajectoriesCsv: step must be a finite number > 0");
        out << "t";
        for (const std::string &n : qualifiedJointNames(problem))
            out << "," << n;
        out << "\n";
        double end = 0.0;
        for (const scene::Trajectory &t : plan.robotTrajectories)
            if (!t.times.empty())
                end = std::max(end, t.times.back());
        std::vector<std::size_t> cursor(plan.robotTrajectories.size(), 0);
        auto row = [&](double time) {
            out << formatNumber(time);
            for (std::size_t r = 0; r < problem.robots.size(); ++r)
            {
                const int dof = problem.robots[r].model->dof();
                for (int j = 0; j < dof; ++j)
                {
                    double v = 0.0;
                    if (r < plan.robotTrajectories.size())
                    {
                        std::size_t c = cursor[r];
                        v = sampleAt(plan.robotTrajectories[r], static_cast<std::size_t>(j), time, c);
                        if (j + 1 == dof)
                            cursor[r] = c;
                    }
                    out << "," << formatNumber(v);
                }
            }
            out << "\n";
        };
        // Rows at k * step (not accumulated, so no drift), then the end time itself. A step far
        // below the plan's length would fill the disk: refuse more than kMaxCsvRows rows.
        const double rowCount = std::floor(end / step + 1e-9);
        if (!(rowCount <= static_cast<double>(kMaxCsvRows)))
            throw std::invalid_argument("writeTrajectoriesCsv: a step of " + formatNumber(step) + " s over " +
                                        formatNumber(end) + " s gives more than " + std::to_string(kMaxCsvRows) +
                                        " rows");
        const long rows = static_cast<long>(rowCount);
        for (long k = 0; k <= rows; ++k)
            row(static_cast<double>(k) * step);
        if (static_cast<double>(rows) * step < end - 1e-9)
            row(end);
        if (!out)
            throw std::runtime_error("writing trajectories.csv failed");
    }
}  // namespace stamp::tamp
