// SPDX-License-Identifier: BSD-3-Clause
#include <stamp/tamp/SceneFile.h>

#include <stamp/tamp/ProblemChecks.h>

#include <stamp/scene/ReachEnvelope.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace stamp::tamp
{
    namespace
    {
        constexpr double kPi = 3.14159265358979323846;

        std::string location(const std::string &file, int line, int column)
        {
            std::string s = file;
            if (line > 0)
                s += ":" + std::to_string(line);
            if (line > 0 && column > 0)
                s += ":" + std::to_string(column);
            return s;
        }

        std::string joined(const std::vector<std::string> &names)
        {
            std::string s;
            for (const std::string &n : names)
                s += (s.empty() ? "" : ", ") + n;
            return s;
        }

        /** Default name prefix of a robot type (the paper's figures call them so). */
        std::string defaultPrefix(const std::string &type)
        {
            if (type == "mobile_manipulator")
                return "mm";
            if (type == "iiwa_mobile")
                return "kuka";
            if (type == "tower_crane")
                return "crane";
            return type;
        }

        /** Reads one scene document; every accessor knows the file and reports the node's place. */
        class Reader
        {
        public:
            explicit Reader(std::string file) : file_(std::move(file)) {}

            /** The folder that paths in the file are relative to (the file's own folder). */
            std::filesystem::path baseDir() const
            {
                const std::filesystem::path dir = std::filesystem::path(file_).parent_path();
                return dir.empty() ? std::filesystem::path(".") : dir;
            }

            [[noreturn]] void fail(const YAML::Node &node, const std::string &field, const std::string &reason) const
            {
                const YAML::Mark mark = node.IsDefined() ? node.Mark() : YAML::Mark::null_mark();
                fail(mark, field, reason);
            }
            [[noreturn]] void fail(const YAML::Mark &mark, const std::string &field, const std::string &reason) const
            {
                const bool known = mark.line >= 0;
                throw SceneError(file_, known ? mark.line + 1 : 0, known ? mark.column + 1 : 0, field, reason);
            }

            /** Requires a mapping whose keys are all in \a allowed (a typo is an error, not a default). */
            void checkMap(const YAML::Node &node, const std::string &field,
                          const std::vector<std::string> &allowed) const
            {
                if (!node.IsMap())
                    fail(node, field, "expected a mapping with keys " + joined(allowed));
                std::set<std::string> seen;
                for (auto it = node.begin(); it != node.end(); ++it)
                {
                    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
                    const std::string where = field.empty() ? key : field + "." + key;
                    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
                        fail(it->first.Mark(), where, "unknown key (known here: " + joined(allowed) + ")");
                    if (!seen.insert(key).second)
                        fail(it->first.Mark(), where, "given twice");
                }
            }

            static std::string sub(const std::string &field, const std::string &key)
            {
                return field.empty() ? key : field + "." + key;
            }
            static std::string index(const std::string &field, std::size_t i)
            {
                return field + "[" + std::to_string(i) + "]";
            }

            double number(const YAML::Node &node, const std::string &field) const
            {
                if (!node.IsScalar())
                    fail(node, field, "expected a number");
                const std::string &s = node.Scalar();
                errno = 0;
                char *end = nullptr;
                const double v = std::strtod(s.c_str(), &end);
                if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
                    fail(node, field, "'" + s + "' is not a number");
                if (!std::isfinite(v))
                    fail(node, field, "expected a finite number");
                return v;
            }
            double number(const YAML::Node &node, const std::string &field, double lo, double hi,
                          const std::string &range) const
            {
                const double v = number(node, field);
                if (v < lo || v > hi)
                    fail(node, field, node.Scalar() + " is out of range (" + range + ")");
                return v;
            }
            long integer(const YAML::Node &node, const std::string &field) const
            {
                if (!node.IsScalar())
                    fail(node, field, "expected a whole number");
                const std::string &s = node.Scalar();
                errno = 0;
                char *end = nullptr;
                const long v = std::strtol(s.c_str(), &end, 10);
                if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
                    fail(node, field, "'" + s + "' is not a whole number");
                return v;
            }
            std::string string(const YAML::Node &node, const std::string &field) const
            {
                if (!node.IsScalar())
                    fail(node, field, "expected a string");
                return node.Scalar();
            }
            /** A string that must be one of \a words ("'x': expected a, b or c" otherwise). */
            std::string oneOf(const YAML::Node &node, const std::string &field,
                              const std::vector<std::string> &words) const
            {
                const std::string s = string(node, field);
                if (std::find(words.begin(), words.end(), s) != words.end())
                    return s;
                std::string expected;
                for (std::size_t i = 0; i < words.size(); ++i)
                    expected += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
                fail(node, field, "'" + s + "': expected " + expected);
            }
            bool boolean(const YAML::Node &node, const std::string &field) const
            {
                const std::string s = string(node, field);
                if (s == "true" || s == "yes" || s == "on")
                    return true;
                if (s == "false" || s == "no" || s == "off")
                    return false;
                fail(node, field, "'" + s + "' is not true or false");
            }
            Eigen::VectorXd vector(const YAML::Node &node, const std::string &field, std::size_t n) const
            {
                if (!node.IsSequence() || node.size() != n)
                    fail(node, field, "expected a list of " + std::to_string(n) + " numbers");
                Eigen::VectorXd v(static_cast<Eigen::Index>(n));
                for (std::size_t i = 0; i < n; ++i)
                    v[static_cast<Eigen::Index>(i)] = number(node[i], index(field, i));
                return v;
            }
            /** {xyz: [x, y, z], rpy: [roll, pitch, yaw]}, both optional (zero). */
            Eigen::Isometry3d pose(const YAML::Node &node, const std::string &field) const
            {
                checkMap(node, field, {"xyz", "rpy"});
                return xyzRpy(node, field);
            }
            /** The optional xyz and rpy keys of a mapping (checked by the caller) as a pose. */
            Eigen::Isometry3d xyzRpy(const YAML::Node &node, const std::string &field) const
            {
                Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
                if (node["xyz"])
                    xyz = vector(node["xyz"], sub(field, "xyz"), 3);
                if (node["rpy"])
                    rpy = vector(node["rpy"], sub(field, "rpy"), 3);
                return scene::poseFromXyzRpy(xyz, rpy);
            }
            /** Exactly one of box: [x, y, z], cylinder: {radius, length}, sphere: r in \a node
                (a mapping that may hold other keys, checked by the caller). */
            scene::Shape shape(const YAML::Node &node, const std::string &field, bool partsOnly) const
            {
                const int given = (node["box"] ? 1 : 0) + (node["cylinder"] ? 1 : 0) + (node["sphere"] ? 1 : 0);
                if (given != 1)
                    fail(node, field,
                         partsOnly ? "give exactly one shape: box: [x, y, z] or cylinder: {radius, length}"
                                   : "give exactly one shape: box, cylinder or sphere");
                scene::Shape shape;
                if (node["box"])
                {
                    const Eigen::Vector3d size = vector(node["box"], sub(field, "box"), 3);
                    if ((size.array() <= 0.0).any())
                        fail(node["box"], sub(field, "box"), "edge lengths must be > 0");
                    shape = scene::Shape::box(size);
                }
                else if (node["cylinder"])
                {
                    const YAML::Node c = node["cylinder"];
                    const std::string f = sub(field, "cylinder");
                    checkMap(c, f, {"radius", "length"});
                    if (!c["radius"] || !c["length"])
                        fail(c, f, "needs radius and length");
                    const double r = number(c["radius"], sub(f, "radius"));
                    const double l = number(c["length"], sub(f, "length"));
                    if (r <= 0.0 || l <= 0.0)
                        fail(c, f, "radius and length must be > 0");
                    shape = scene::Shape::cylinder(r, l);
                }
                else
                {
                    if (partsOnly)
                        fail(node["sphere"], sub(field, "sphere"), "parts are boxes or cylinders");
                    const double r = number(node["sphere"], sub(field, "sphere"));
                    if (r <= 0.0)
                        fail(node["sphere"], sub(field, "sphere"), "radius must be > 0");
                    shape = scene::Shape::sphere(r);
                }
                return shape;
            }

        private:
            std::string file_;
        };

        /** Where a robot came from in the file (for messages about the loaded problem). */
        struct RobotOrigin
        {
            std::string field;  // e.g. "robots[1]"
            YAML::Mark mark;
        };

        struct SupplyRule
        {
            bool keep{false};
            std::optional<SupplySpiral> spiral;
            YAML::Mark mark{YAML::Mark::null_mark()};
            YAML::Mark baseRadiusMark{YAML::Mark::null_mark()};
        };

        struct Loaded
        {
            Problem problem;
            std::vector<RobotOrigin> robotOrigins;  // per robot of the problem
            std::vector<YAML::Mark> partMarks;      // per part (the building's for generated ones)
            /** Per part: the marks of its keys (name, shape, goal, start) where the file gives them. */
            std::vector<std::map<std::string, YAML::Mark>> partKeyMarks;
            std::vector<YAML::Mark> staticMarks;  // per static body
            YAML::Mark supplyMark{YAML::Mark::null_mark()};
            bool supplyFromSpiral{false};
            std::string generator;  // the building generator used, if any
        };

        SupplyRule readSupply(const Reader &in, const YAML::Node &node)
        {
            SupplyRule rule;
            rule.mark = node.Mark();
            if (node.IsScalar())
            {
                if (node.Scalar() != "keep")
                    in.fail(node, "supply", "expected 'keep' or a mapping with 'spiral'");
                rule.keep = true;
                return rule;
            }
            in.checkMap(node, "supply", {"spiral"});
            if (!node["spiral"])
                in.fail(node, "supply", "expected 'keep' or a mapping with 'spiral'");
            const YAML::Node spiralNode = node["spiral"];
            const std::string field = "supply.spiral";
            in.checkMap(spiralNode, field,
                        {"centre", "base_radius", "radial_step", "gap", "start_angle", "orientation", "order"});
            SupplySpiral spiral;
            if (spiralNode["centre"])
                spiral.centre = in.vector(spiralNode["centre"], Reader::sub(field, "centre"), 2);
            if (spiralNode["base_radius"])
            {
                spiral.baseRadius =
                    in.number(spiralNode["base_radius"], Reader::sub(field, "base_radius"), 0.1, 100.0, "0.1 .. 100 m");
                rule.baseRadiusMark = spiralNode["base_radius"].Mark();
            }
            else
                rule.baseRadiusMark = spiralNode.Mark();
            if (spiralNode["radial_step"])
                spiral.radialStepPerPart = in.number(spiralNode["radial_step"], Reader::sub(field, "radial_step"), 0.0,
                                                     1.0, "0 .. 1 m per part");
            if (spiralNode["gap"])
                spiral.gap = in.number(spiralNode["gap"], Reader::sub(field, "gap"), 0.0, 2.0, "0 .. 2 m");
            if (spiralNode["start_angle"])
                spiral.startAngle = in.number(spiralNode["start_angle"], Reader::sub(field, "start_angle"));
            if (spiralNode["orientation"])
                spiral.upright = in.oneOf(spiralNode["orientation"], Reader::sub(field, "orientation"),
                                          {"flat", "upright"}) == "upright";
            if (spiralNode["order"])
                spiral.assemblyOrder =
                    in.oneOf(spiralNode["order"], Reader::sub(field, "order"), {"parts", "assembly"}) == "assembly";
            rule.spiral = spiral;
            return rule;
        }

        /** A spiral starting inside the building pushes every part outwards in 1 cm steps past
            all the goals: minutes for the pavilion from 0.2 m (found by fuzz/fuzz_scene_loader).
            Refused when most goals reach beyond the base radius (a few outlying parts cost
            little); absurd coordinates are ProblemChecks' to name. */
        void checkSpiralOutsideBuilding(const Reader &in, const SupplyRule &supply, const Building &building)
        {
            double reach = 0.0;
            std::size_t beyond = 0;
            for (const Part &part : building.parts)
            {
                double r = 0.0;
                for (const Eigen::Vector3d &corner : part.goalBox().corners())
                    r = std::max(r, (corner.head<2>() - supply.spiral->centre).norm());
                reach = std::max(reach, r);
                beyond += r > supply.spiral->baseRadius ? 1 : 0;
            }
            if (2 * beyond > building.parts.size() && reach <= ProblemCheckOptions{}.maxCoordinate)
            {
                char why[240];
                std::snprintf(why, sizeof why,
                              "%.3g m starts inside the building: %zu of its %zu goals reach farther from the "
                              "spiral's centre (up to %.3g m); give at least %.3g m (the supply lies around the "
                              "building)",
                              supply.spiral->baseRadius, beyond, building.parts.size(), reach,
                              std::ceil(reach * 100.0) / 100.0);
                in.fail(supply.baseRadiusMark, "supply.spiral.base_radius", why);
            }
        }

        /** The parts' start poses by the supply rule: the file's spiral, else a generator's own
            supply, else the starts the file gives (or `keep`). */
        void applySupply(const Reader &in, const SupplyRule &supply, bool generated, bool dropped, Loaded &loaded)
        {
            Building &building = loaded.problem.building;
            if (supply.spiral)
            {
                checkSpiralOutsideBuilding(in, supply, building);
                layOutSupplySpiral(building, *supply.spiral);
                loaded.supplyFromSpiral = true;
            }
            else if (generated && !supply.keep)
            {
                // The generator's own supply (the two-arm stack's table positions are fixed, the
                // others a spiral), re-laid when parts were dropped so that the kept ones lie on
                // the spiral's first turns.
                loaded.supplyFromSpiral = loaded.generator != "two_arm_stack";
                if (dropped && loaded.supplyFromSpiral)
                {
                    SupplySpiral spiral;
                    spiral.upright = loaded.generator == "well";  // as makeWell() lays its segments
                    layOutSupplySpiral(building, spiral);
                }
            }
        }

        /** A generated building by name (\a where: the node that names it, for the message). */
        void generateBuilding(const Reader &in, const YAML::Node &where, const std::string &field,
                              const std::string &name, Loaded &out)
        {
            try
            {
                out.problem.building = makeBuilding(name);
                out.generator = name;
            }
            catch (const std::invalid_argument &)
            {
                in.fail(where, field, "unknown building '" + name + "' (known: " + joined(buildingNames()) + ")");
            }
        }

        /** building.parts: {name, box | cylinder, goal, start} each, with the marks of their keys. */
        void readInlineParts(const Reader &in, const YAML::Node &parts, Loaded &out)
        {
            if (!parts.IsSequence() || parts.size() == 0)
                in.fail(parts, "building.parts", "expected a non-empty list of parts");
            for (std::size_t i = 0; i < parts.size(); ++i)
            {
                const YAML::Node node = parts[i];
                const std::string field = Reader::index("building.parts", i);
                in.checkMap(node, field, {"name", "box", "cylinder", "goal", "start"});
                Part part;
                part.id = i;
                part.name =
                    node["name"] ? in.string(node["name"], Reader::sub(field, "name")) : "part_" + std::to_string(i);
                part.shape = in.shape(node, field, true);
                if (!node["goal"])
                    in.fail(node, field, "needs a goal pose (goal: {xyz: [...], rpy: [...]})");
                part.X_world_goal = in.pose(node["goal"], Reader::sub(field, "goal"));
                // No start: the supply rule must give one (checked after reading the supply).
                part.X_world_start.matrix().setConstant(std::numeric_limits<double>::quiet_NaN());
                if (node["start"])
                    part.X_world_start = in.pose(node["start"], Reader::sub(field, "start"));
                out.problem.building.parts.push_back(part);
                out.partMarks.push_back(node.Mark());
                std::map<std::string, YAML::Mark> keys;
                for (const char *key : {"name", "goal", "start"})
                    if (node[key])
                        keys[key] = node[key].Mark();
                keys["shape"] = (node["box"] ? node["box"] : node["cylinder"]).Mark();
                out.partKeyMarks.push_back(keys);
            }
        }

        /** building.edges: [part, part] name pairs, as indices into \a parts. */
        std::vector<AssemblyEdge> readEdges(const Reader &in, const YAML::Node &node, const std::vector<Part> &parts)
        {
            if (!node.IsSequence())
                in.fail(node, "building.edges", "expected a list of [part, part] name pairs");
            std::vector<AssemblyEdge> edges;
            for (std::size_t i = 0; i < node.size(); ++i)
            {
                const std::string field = Reader::index("building.edges", i);
                if (!node[i].IsSequence() || node[i].size() != 2)
                    in.fail(node[i], field, "expected a pair [part, part]");
                std::size_t ends[2];
                for (std::size_t k = 0; k < 2; ++k)
                {
                    const std::string name = in.string(node[i][k], Reader::index(field, k));
                    auto it = std::find_if(parts.begin(), parts.end(), [&](const Part &p) { return p.name == name; });
                    if (it == parts.end())
                        in.fail(node[i][k], Reader::index(field, k), "no part named '" + name + "'");
                    ends[k] = static_cast<std::size_t>(it - parts.begin());
                }
                if (ends[0] == ends[1])
                    in.fail(node[i], field, "an edge joins two different parts");
                edges.emplace_back(ends[0], ends[1]);
            }
            return edges;
        }

        /** Keeps the first parts (building.first, or --parts, whichever is fewer); true when
            parts were dropped. */
        bool keepFirstParts(std::optional<long> first, const SceneOverrides &overrides, Loaded &out)
        {
            Building &building = out.problem.building;
            if (overrides.parts)
            {
                if (*overrides.parts < 1)
                    throw SceneError("--parts", 0, 0, "", "must be >= 1");
                first = first ? std::min<long>(*first, *overrides.parts) : *overrides.parts;
            }
            if (!first || static_cast<std::size_t>(*first) >= building.parts.size())
                return false;
            const std::size_t n = static_cast<std::size_t>(*first);
            building.parts.resize(n);
            out.partMarks.resize(n);
            out.partKeyMarks.resize(n);
            if (building.edges)
            {
                // Edges to dropped parts go; the rest keep their (unchanged) indices.
                auto &edges = *building.edges;
                edges.erase(std::remove_if(edges.begin(), edges.end(),
                                           [n](const AssemblyEdge &e) { return e.first >= n || e.second >= n; }),
                            edges.end());
            }
            return true;
        }

        /** The building: a generator name, or a mapping with a generator or inline parts. */
        void readBuilding(const Reader &in, const YAML::Node &node, const SceneOverrides &overrides, Loaded &out,
                          bool &generated, bool &dropped)
        {
            Building &building = out.problem.building;
            generated = false;
            std::optional<long> first;
            if (node.IsScalar())
            {
                generateBuilding(in, node, "building", node.Scalar(), out);
                generated = true;
            }
            else
            {
                in.checkMap(node, "building", {"generator", "name", "parts", "edges", "first"});
                if (node["generator"] && node["parts"])
                    in.fail(node, "building", "give either 'generator' or 'parts', not both");
                if (node["generator"])
                {
                    generateBuilding(in, node["generator"], "building.generator",
                                     in.string(node["generator"], "building.generator"), out);
                    generated = true;
                }
                else if (node["parts"])
                    readInlineParts(in, node["parts"], out);
                else
                    in.fail(node, "building",
                            "needs 'generator' (one of " + joined(buildingNames()) + ") or a list of 'parts'");
                if (node["name"])
                    building.name = in.string(node["name"], "building.name");
                else if (!generated)
                    building.name = "custom";
                if (node["first"])
                {
                    first = in.integer(node["first"], "building.first");
                    if (*first < 1)
                        in.fail(node["first"], "building.first", "must be >= 1");
                }
                if (node["edges"])
                    building.edges = readEdges(in, node["edges"], building.parts);
            }
            if (generated)
            {
                out.partMarks.assign(building.parts.size(), node.Mark());
                out.partKeyMarks.assign(building.parts.size(), {});
            }
            dropped = keepFirstParts(first, overrides, out);
        }

        /** A robot group's type: a robot model name (searched in --robot-path, then
            resources/robots) or the path of a URDF file, relative to the scene file (a user's own
            robot, its sidecar <stem>.robot.json beside it). */
        struct RobotType
        {
            std::string written;   // as the file gives it
            std::string urdfPath;  // the model file it names
            bool byPath{false};    // given as a path rather than a model name
            std::string stem() const { return std::filesystem::path(urdfPath).stem().string(); }
        };

        RobotType readRobotType(const Reader &in, const YAML::Node &group, const std::string &field,
                                const SceneOverrides &overrides, const std::vector<std::string> &known)
        {
            if (!group["type"])
                in.fail(group, field, "needs a type (one of " + joined(known) + ")");
            RobotType type;
            type.written = in.string(group["type"], Reader::sub(field, "type"));
            const std::string &written = type.written;
            type.byPath = written.size() > 5 && written.compare(written.size() - 5, 5, ".urdf") == 0;
            if (type.byPath)
            {
                std::filesystem::path path(written);
                if (path.is_relative())
                    path = in.baseDir() / path;
                type.urdfPath = path.lexically_normal().string();
                std::error_code ec;
                if (!std::filesystem::is_regular_file(type.urdfPath, ec))
                    in.fail(group["type"], Reader::sub(field, "type"),
                            "no URDF file '" + type.urdfPath + "' (a path is relative to the scene file's folder)");
            }
            else
            {
                type.urdfPath = findRobotType(written, overrides.robotPath);
                if (type.urdfPath.empty())
                    in.fail(group["type"], Reader::sub(field, "type"),
                            "unknown robot type '" + written + "' (known: " + joined(known) +
                                "); or give the path of a .urdf file");
            }
            return type;
        }

        /** How many robots group \a g has: its count, else the number of its poses, else one;
            --robots sets it for the first group. */
        long readRobotCount(const Reader &in, const YAML::Node &group, const std::string &field, std::size_t g,
                            const SceneOverrides &overrides)
        {
            long count = 1;
            if (group["count"])
            {
                count = in.integer(group["count"], Reader::sub(field, "count"));
                if (count < 1)
                    in.fail(group["count"], Reader::sub(field, "count"),
                            std::to_string(count) + ": the number of robots must be >= 1");
                if (count > 100)
                    in.fail(group["count"], Reader::sub(field, "count"), "at most 100 robots per group");
            }
            else if (group["poses"] && group["poses"].IsSequence())
                count = static_cast<long>(group["poses"].size());
            if (g == 0 && overrides.robots)
            {
                if (*overrides.robots < 1)
                    throw SceneError("--robots", 0, 0, "",
                                     std::to_string(*overrides.robots) + ": the number of robots must be >= 1");
                if (group["poses"])
                    in.fail(group["poses"], Reader::sub(field, "poses"),
                            "--robots cannot change the number of robots of a group with explicit poses "
                            "(give it a ring layout)");
                count = *overrides.robots;
            }
            return count;
        }

        /** The group's robot before placement: its model and end effector (end_effector, or the
            model's default). */
        RobotSetup readRobotPrototype(const Reader &in, const YAML::Node &group, const std::string &field,
                                      const RobotType &type, const std::string &prefix)
        {
            RobotSetup prototype;
            try
            {
                prototype = type.byPath || type.urdfPath != findRobotType(type.written)
                                ? makeRobotFromFile(prefix, type.urdfPath)
                                : makeRobot(prefix, type.written);
            }
            catch (const std::exception &e)
            {
                in.fail(group["type"], Reader::sub(field, "type"), std::string("cannot load the model: ") + e.what());
            }
            const scene::RobotModel &model = *prototype.model;
            if (group["end_effector"])
            {
                prototype.endEffector = in.string(group["end_effector"], Reader::sub(field, "end_effector"));
                if (!model.findEndEffector(prototype.endEffector))
                {
                    std::vector<std::string> names;
                    for (const auto &ee : model.endEffectors())
                        names.push_back(ee.name);
                    in.fail(group["end_effector"], Reader::sub(field, "end_effector"),
                            "model '" + type.written + "' has no end effector '" + prototype.endEffector +
                                "' (it has: " + joined(names) + ")");
                }
            }
            return prototype;
        }

        /** The group's initial configuration: the model's home with the joints `initial` names. */
        Eigen::VectorXd readInitialConfiguration(const Reader &in, const YAML::Node &group, const std::string &field,
                                                 const scene::RobotModel &model, const std::string &type)
        {
            Eigen::VectorXd q = model.home();
            if (!group["initial"])
                return q;
            const YAML::Node initial = group["initial"];
            const std::string fieldInitial = Reader::sub(field, "initial");
            if (!initial.IsMap())
                in.fail(initial, fieldInitial, "expected a mapping joint: position");
            const std::vector<std::string> joints = model.variableNames();
            for (auto it = initial.begin(); it != initial.end(); ++it)
            {
                const std::string joint = in.string(it->first, fieldInitial);
                const int k = model.variableIndex(joint);
                if (k < 0)
                    in.fail(it->first.Mark(), Reader::sub(fieldInitial, joint),
                            "model '" + type + "' has no joint '" + joint + "' (joints: " + joined(joints) + ")");
                q[k] = in.number(it->second, Reader::sub(fieldInitial, joint));
            }
            return q;
        }

        /** The base pose (x, y, z, yaw) and name of one robot of a group. */
        struct Placement
        {
            std::string name;
            Eigen::Vector4d xyzYaw;
            YAML::Mark mark;
            std::string field;
            bool standby{false};  ///< on a ring's outer circle: waits beyond the supply
        };

        /** ring: {radius, centre, start_angle, facing, min_spacing, max_radius, outer_radius}:
            \a count robots evenly on a circle; those that do not fit min_spacing apart within
            max_radius evenly on a second circle of outer_radius, on standby. */
        std::vector<Placement> ringPlacements(const Reader &in, const YAML::Node &ring, const std::string &field,
                                              long count, const std::string &prefix)
        {
            in.checkMap(ring, field,
                        {"radius", "centre", "start_angle", "facing", "min_spacing", "max_radius", "outer_radius"});
            if (!ring["radius"])
                in.fail(ring, field, "needs a radius (m)");
            const double radius = in.number(ring["radius"], Reader::sub(field, "radius"), 0.0, 100.0, "0 .. 100 m");
            const auto optionalNumber = [&](const char *key, double lo, double hi, const char *range, double fallback) {
                return ring[key] ? in.number(ring[key], Reader::sub(field, key), lo, hi, range) : fallback;
            };
            const double spacing = optionalNumber("min_spacing", 0.0, 20.0, "0 .. 20 m", 0.0);
            const double maxRadius =
                optionalNumber("max_radius", radius, 100.0, "radius .. 100 m", std::numeric_limits<double>::infinity());
            const double outerRadius = optionalNumber("outer_radius", 0.0, 100.0, "0 .. 100 m", 0.0);
            if ((ring["max_radius"] || ring["outer_radius"]) && !ring["min_spacing"])
                in.fail(ring, field, "max_radius and outer_radius need min_spacing");
            if (ring["outer_radius"] && !ring["max_radius"])
                in.fail(ring, field, "outer_radius needs max_radius (where the ring stops growing)");
            if (ring["outer_radius"] && outerRadius <= maxRadius)
                in.fail(ring["outer_radius"], Reader::sub(field, "outer_radius"),
                        "must be larger than max_radius (" + std::to_string(maxRadius) + " m)");
            // Many robots on a small ring would stand shoulder to shoulder, a fence every trip
            // between the supply and the building has to squeeze through: the ring grows until
            // neighbours are min_spacing apart (chord length), up to max_radius; the robots that
            // do not fit then wait on the outer circle (beyond the supply: tracker issue 25).
            const auto neededRadius = [spacing](long n) {
                return n > 1 ? spacing / (2.0 * std::sin(kPi / static_cast<double>(n))) : 0.0;
            };
            long inner = count;
            while (inner > 1 && neededRadius(inner) > maxRadius + 1e-9)
                --inner;
            if (inner < count && !ring["outer_radius"])
                in.fail(ring, field,
                        std::to_string(count) + " robots do not fit " + std::to_string(spacing) +
                            " m apart within max_radius " + std::to_string(maxRadius) + " m (at most " +
                            std::to_string(inner) + "); give outer_radius for the others");
            const long outer = count - inner;
            if (outer > 1 && 2.0 * outerRadius * std::sin(kPi / static_cast<double>(outer)) < spacing - 1e-9)
                in.fail(ring["outer_radius"], Reader::sub(field, "outer_radius"),
                        "too small for the " + std::to_string(outer) + " robots left to stand " +
                            std::to_string(spacing) + " m apart");
            Eigen::Vector2d centre = Eigen::Vector2d::Zero();
            if (ring["centre"])
                centre = in.vector(ring["centre"], Reader::sub(field, "centre"), 2);
            const double start =
                ring["start_angle"] ? in.number(ring["start_angle"], Reader::sub(field, "start_angle")) : 0.0;
            const std::string facing = ring["facing"] ? in.oneOf(ring["facing"], Reader::sub(field, "facing"),
                                                                 {"centre", "outward", "tangent"})
                                                      : "centre";
            std::vector<Placement> placements;
            const auto onCircle = [&](double r, long n, double offset, bool standby) {
                for (long i = 0; i < n; ++i)
                {
                    const double angle = start + 2.0 * kPi * (static_cast<double>(i) + offset) / static_cast<double>(n);
                    double yaw = angle + kPi;
                    if (facing == "outward")
                        yaw = angle;
                    else if (facing == "tangent")
                        yaw = angle + 0.5 * kPi;
                    yaw = std::remainder(yaw, 2.0 * kPi);
                    placements.push_back(
                        {prefix + std::to_string(placements.size() + 1),
                         Eigen::Vector4d(centre.x() + r * std::cos(angle), centre.y() + r * std::sin(angle), 0.0, yaw),
                         ring.Mark(), field, standby});
                }
            };
            onCircle(std::max(radius, neededRadius(inner)), inner, 0.0, false);
            // Half a step round, between the inner robots. The ring holds all the robots the
            // work zone has room for; the others are the team's reserve (RobotSetup::standby).
            onCircle(outerRadius, outer, 0.5, true);
            return placements;
        }

        /** poses: [{name, x, y, z, yaw}, ...]: one per robot of the group. */
        std::vector<Placement> listedPlacements(const Reader &in, const YAML::Node &group, const std::string &field,
                                                long count, const std::string &prefix)
        {
            const YAML::Node poses = group["poses"];
            const std::string fieldPoses = Reader::sub(field, "poses");
            if (!poses.IsSequence() || poses.size() == 0)
                in.fail(poses, fieldPoses, "expected a non-empty list of {name, x, y, z, yaw}");
            if (static_cast<long>(poses.size()) != count)
                in.fail(group["count"], Reader::sub(field, "count"),
                        std::to_string(count) + " robots but " + std::to_string(poses.size()) + " poses");
            std::vector<Placement> placements;
            for (std::size_t i = 0; i < poses.size(); ++i)
            {
                const YAML::Node pose = poses[i];
                const std::string fieldPose = Reader::index(fieldPoses, i);
                in.checkMap(pose, fieldPose, {"name", "x", "y", "z", "yaw"});
                Eigen::Vector4d xyzYaw = Eigen::Vector4d::Zero();
                const char *keys[4] = {"x", "y", "z", "yaw"};
                for (int k = 0; k < 4; ++k)
                    if (pose[keys[k]])
                        xyzYaw[k] = in.number(pose[keys[k]], Reader::sub(fieldPose, keys[k]));
                const std::string name = pose["name"]
                                             ? in.string(pose["name"], Reader::sub(fieldPose, "name"))
                                             : (count == 1 && group["name"] ? prefix : prefix + std::to_string(i + 1));
                placements.push_back({name, xyzYaw, pose.Mark(), fieldPose});
            }
            return placements;
        }

        /** One robot of a group at its placement: a planar base's joints carry the pose, any
            other base is posed by X_world_base. */
        RobotSetup placeRobot(const Reader &in, const YAML::Node &group, const std::string &field,
                              const RobotSetup &prototype, const Eigen::VectorXd &q, const Placement &placement,
                              const std::string &type)
        {
            const scene::RobotModel &model = *prototype.model;
            RobotSetup robot = prototype;
            robot.name = placement.name;
            robot.q_initial = q;
            robot.standby =
                group["standby"] ? in.boolean(group["standby"], Reader::sub(field, "standby")) : placement.standby;
            if (scene::hasPlanarBase(model))
            {
                // The base joints carry the pose; the URDF root stays at the origin (lifted by z
                // if given, e.g. a platform).
                robot.X_world_base = Eigen::Isometry3d::Identity();
                robot.X_world_base.translation().z() = placement.xyzYaw[2];
                robot.q_initial[0] = placement.xyzYaw[0];
                robot.q_initial[1] = placement.xyzYaw[1];
                robot.q_initial[2] = placement.xyzYaw[3];
                const Eigen::VectorXd &lower = model.lowerLimits(), &upper = model.upperLimits();
                for (int k = 0; k < 3; ++k)
                    if (robot.q_initial[k] < lower[k] || robot.q_initial[k] > upper[k])
                        in.fail(placement.mark, placement.field,
                                "robot '" + placement.name + "': base " +
                                    model.variableNames()[static_cast<std::size_t>(k)] + " = " +
                                    std::to_string(robot.q_initial[k]) + " is outside the joint limits [" +
                                    std::to_string(lower[k]) + ", " + std::to_string(upper[k]) + "]");
            }
            else
                robot.X_world_base =
                    scene::poseFromXyzRpy(placement.xyzYaw.head<3>(), Eigen::Vector3d(0.0, 0.0, placement.xyzYaw[3]));
            if (!model.withinLimits(robot.q_initial, 1e-9))
                in.fail(group["initial"] ? group["initial"] : group,
                        group["initial"] ? Reader::sub(field, "initial") : field,
                        "the initial configuration is outside the joint limits of '" + type + "'");
            return robot;
        }

        /** robots: a list of groups {type, count, name, end_effector, ring | poses, initial,
            standby}. */
        void readRobots(const Reader &in, const YAML::Node &node, const SceneOverrides &overrides, Loaded &out)
        {
            if (!node.IsSequence() || node.size() == 0)
                in.fail(node, "robots", "expected a non-empty list of robot groups");
            const std::vector<std::string> known = knownRobotTypes(overrides.robotPath);
            std::map<std::string, std::string> nameOwner;  // robot name -> field that made it
            for (std::size_t g = 0; g < node.size(); ++g)
            {
                const YAML::Node group = node[g];
                const std::string field = Reader::index("robots", g);
                in.checkMap(group, field,
                            {"type", "count", "name", "end_effector", "ring", "poses", "initial", "standby"});
                const RobotType type = readRobotType(in, group, field, overrides, known);
                if (group["ring"] && group["poses"])
                    in.fail(group, field, "give either 'ring' or 'poses', not both");
                if (!group["ring"] && !group["poses"])
                    in.fail(group, field, "needs a layout: ring: {radius: ...} or poses: [{x: ..., y: ..., yaw: ...}]");
                const long count = readRobotCount(in, group, field, g, overrides);
                const std::string prefix =
                    group["name"] ? in.string(group["name"], Reader::sub(field, "name")) : defaultPrefix(type.stem());
                const RobotSetup prototype = readRobotPrototype(in, group, field, type, prefix);
                const Eigen::VectorXd q = readInitialConfiguration(in, group, field, *prototype.model, type.written);
                const std::vector<Placement> placements =
                    group["ring"] ? ringPlacements(in, group["ring"], Reader::sub(field, "ring"), count, prefix)
                                  : listedPlacements(in, group, field, count, prefix);
                for (const Placement &placement : placements)
                {
                    if (placement.name.empty() || placement.name.find('/') != std::string::npos)
                        in.fail(placement.mark, placement.field,
                                "robot name '" + placement.name + "' must be non-empty without '/'");
                    auto [it, fresh] = nameOwner.emplace(placement.name, placement.field);
                    if (!fresh)
                        in.fail(placement.mark, placement.field,
                                "robot name '" + placement.name + "' already used by " + it->second);
                    out.problem.robots.push_back(placeRobot(in, group, field, prototype, q, placement, type.written));
                    out.robotOrigins.push_back({placement.field, placement.mark});
                }
            }
        }

        void readStatics(const Reader &in, const YAML::Node &node, Loaded &out)
        {
            if (!node.IsSequence())
                in.fail(node, "statics", "expected a list of static bodies");
            for (std::size_t s = 0; s < node.size(); ++s)
            {
                const YAML::Node entry = node[s];
                const std::string field = Reader::index("statics", s);
                in.checkMap(entry, field, {"name", "pose", "shapes"});
                StaticBody body;
                body.name = entry["name"] ? in.string(entry["name"], Reader::sub(field, "name"))
                                          : "static_" + std::to_string(s);
                if (body.name == "ground" && out.problem.ground)
                    in.fail(entry["name"] ? entry["name"] : entry, Reader::sub(field, "name"),
                            "'ground' is the ground slab's name (set options.ground: false to model your own)");
                for (const StaticBody &other : out.problem.statics)
                    if (other.name == body.name)
                        in.fail(entry["name"], Reader::sub(field, "name"),
                                "duplicate static body name '" + body.name + "'");
                if (entry["pose"])
                    body.X_world_body = in.pose(entry["pose"], Reader::sub(field, "pose"));
                const YAML::Node shapes = entry["shapes"];
                const std::string fieldShapes = Reader::sub(field, "shapes");
                if (!shapes || !shapes.IsSequence() || shapes.size() == 0)
                    in.fail(shapes ? shapes : entry, fieldShapes, "expected a non-empty list of shapes");
                for (std::size_t k = 0; k < shapes.size(); ++k)
                {
                    const std::string fieldShape = Reader::index(fieldShapes, k);
                    in.checkMap(shapes[k], fieldShape, {"box", "cylinder", "sphere", "xyz", "rpy"});
                    scene::PlacedShape placed;
                    placed.shape = in.shape(shapes[k], fieldShape, false);
                    placed.X_parent_shape = in.xyzRpy(shapes[k], fieldShape);
                    body.shapes.push_back(placed);
                }
                out.problem.statics.push_back(body);
                out.staticMarks.push_back(entry.Mark());
            }
        }

        SceneSourcePosition positionOf(const YAML::Mark &mark, std::string field)
        {
            SceneSourcePosition position;
            if (mark.line >= 0)
            {
                position.line = mark.line + 1;
                position.column = mark.column + 1;
            }
            position.field = std::move(field);
            return position;
        }

        /** What a check made after loading needs to name the file positions of robots and starts. */
        SceneLocations locationsOf(const std::string &source, const Loaded &loaded)
        {
            SceneLocations where;
            where.file = source;
            where.supply = positionOf(loaded.supplyMark, "supply");
            for (const RobotOrigin &origin : loaded.robotOrigins)
                where.robotEntries.push_back(positionOf(origin.mark, origin.field));
            for (std::size_t p = 0; p < loaded.problem.building.parts.size(); ++p)
                where.partStarts.push_back(
                    loaded.supplyFromSpiral
                        ? where.supply
                        : positionOf(loaded.partMarks[p], "building.parts[" + std::to_string(p) + "].start"));
            return where;
        }

        /** The first issue of checkProblemGeometry(), at the line of the field it names. */
        void checkGeometry(const Reader &in, const Loaded &loaded)
        {
            const std::vector<ProblemIssue> issues = checkProblemGeometry(loaded.problem);
            if (issues.empty())
                return;
            const ProblemIssue &issue = issues.front();
            YAML::Mark mark = loaded.supplyMark;
            std::string field = issue.field;
            if (issue.part >= 0)
            {
                const std::size_t p = static_cast<std::size_t>(issue.part);
                mark = loaded.partMarks[p];
                if (issue.key == "start" && loaded.supplyFromSpiral)
                {
                    mark = loaded.supplyMark;
                    field = "supply";
                }
                else if (auto it = loaded.partKeyMarks[p].find(issue.key); it != loaded.partKeyMarks[p].end())
                    mark = it->second;
            }
            else if (issue.robot >= 0)
                mark = loaded.robotOrigins[static_cast<std::size_t>(issue.robot)].mark;
            else if (issue.statik >= 0)
                mark = loaded.staticMarks[static_cast<std::size_t>(issue.statik)];
            in.fail(mark, field, issue.reason);
        }

        /** Rejects NUL bytes in any key or value (a "\0" escape): they would cut names short in C
            strings and end up in the outputs. */
        void checkNoNul(const Reader &in, const YAML::Node &node, const std::string &field)
        {
            if (node.IsScalar())
            {
                if (node.Scalar().find('\0') != std::string::npos)
                    in.fail(node, field, "holds a NUL byte");
            }
            else if (node.IsSequence())
            {
                for (std::size_t i = 0; i < node.size(); ++i)
                    checkNoNul(in, node[i], Reader::index(field, i));
            }
            else if (node.IsMap())
                for (auto it = node.begin(); it != node.end(); ++it)
                {
                    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
                    checkNoNul(in, it->first, field);
                    checkNoNul(in, it->second, Reader::sub(field, key));
                }
        }

        Problem load(const std::string &text, const std::string &source, const SceneOverrides &overrides,
                     SceneLocations *locations)
        {
            Reader in(source);
            if (const std::size_t nul = text.find('\0'); nul != std::string::npos)
            {
                // A raw NUL byte: YAML forbids it, and yaml-cpp would read past or stop at it.
                const std::size_t lineStart = text.rfind('\n', nul);
                const int line = 1 + static_cast<int>(std::count(
                                         text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n'));
                const int column = static_cast<int>(nul - (lineStart == std::string::npos ? 0 : lineStart + 1)) + 1;
                throw SceneError(source, line, column, "", "a NUL byte (the file is binary or corrupt)");
            }
            YAML::Node document;
            try
            {
                document = YAML::Load(text);
            }
            catch (const YAML::ParserException &e)
            {
                in.fail(e.mark, "", "malformed YAML: " + e.msg);
            }
            // Read through a const node: yaml-cpp's non-const operator[] may add the key it looks up.
            const YAML::Node &root = document;
            checkNoNul(in, root, "");
            if (!root.IsMap())
                in.fail(root, "", "the top level must be a mapping (keys format, name, building, robots, ...)");
            in.checkMap(root, "",
                        {"format", "name", "description", "building", "supply", "robots", "statics", "options"});
            if (root["format"] && in.integer(root["format"], "format") != 1)
                in.fail(root["format"], "format", "unsupported scene format (this version reads format 1)");

            Loaded loaded;
            Problem &problem = loaded.problem;
            problem.name =
                root["name"] ? in.string(root["name"], "name") : std::filesystem::path(source).stem().string();
            if (root["description"])
                in.string(root["description"], "description");
            if (root["options"])
            {
                const YAML::Node options = root["options"];
                in.checkMap(options, "options", {"contact_skin", "ground"});
                if (options["contact_skin"])
                    problem.contactSkin =
                        in.number(options["contact_skin"], "options.contact_skin", 0.0, 0.01, "0 .. 0.01 m");
                if (options["ground"])
                    problem.ground = in.boolean(options["ground"], "options.ground");
            }
            if (!root["building"])
                in.fail(root, "building", "missing (a generator name such as 'wall', or a mapping with parts)");
            bool generated = false, dropped = false;
            readBuilding(in, root["building"], overrides, loaded, generated, dropped);

            SupplyRule supply;
            if (root["supply"])
                supply = readSupply(in, root["supply"]);
            loaded.supplyMark = supply.mark;
            applySupply(in, supply, generated, dropped, loaded);
            if (loaded.supplyMark.is_null())
                loaded.supplyMark = root["building"].Mark();
            for (std::size_t p = 0; p < problem.building.parts.size(); ++p)
                if (!problem.building.parts[p].X_world_start.matrix().allFinite())
                    in.fail(loaded.partMarks[p], "building.parts[" + std::to_string(p) + "].start",
                            "missing: give a start pose or a supply spiral (supply: {spiral: {base_radius: ...}})");

            if (!root["robots"])
                in.fail(root, "robots", "missing (a list of robot groups: type, count, ring or poses)");
            readRobots(in, root["robots"], overrides, loaded);
            if (root["statics"])
                readStatics(in, root["statics"], loaded);

            checkGeometry(in, loaded);
            try
            {
                problem.validate();
            }
            catch (const ProblemError &e)
            {
                throw SceneError(source, 0, 0, "", e.what());
            }
            if (locations)
                *locations = locationsOf(source, loaded);
            return problem;
        }

        std::string readFile(const std::string &path)
        {
            std::error_code ec;
            if (!std::filesystem::exists(path, ec))
                throw SceneError(path, 0, 0, "", "no such file (built-in scenes: run `stamp scenes`)");
            if (std::filesystem::is_directory(path, ec))
                throw SceneError(path, 0, 0, "", "is a directory, not a scene file");
            if (!std::filesystem::is_regular_file(path, ec))
                throw SceneError(path, 0, 0, "", "is not a regular file (a device or a pipe)");
            std::ifstream f(path, std::ios::binary);
            if (!f)
                throw SceneError(path, 0, 0, "", "cannot open the file for reading");
            std::ostringstream s;
            s << f.rdbuf();
            if (f.bad())
                throw SceneError(path, 0, 0, "", "error while reading the file");
            return s.str();
        }

        std::string descriptionOf(const std::string &path)
        {
            try
            {
                const YAML::Node root = YAML::LoadFile(path);
                if (root.IsMap() && root["description"] && root["description"].IsScalar())
                    return root["description"].Scalar();
            }
            catch (const YAML::Exception &)
            {}
            return {};
        }
    }  // namespace

    SceneError::SceneError(std::string file, int line, int column, std::string field, std::string reason)
      : ProblemError(location(file, line, column) + ": " + (field.empty() ? std::string() : field + ": ") + reason)
      , file_(std::move(file))
      , line_(line)
      , column_(column)
      , field_(std::move(field))
      , reason_(std::move(reason))
    {}

    SceneError::SceneError(const SceneLocations &where, const SceneSourcePosition &position, std::string reason)
      : SceneError(where.file, position.line, position.column, position.field, std::move(reason))
    {}

    Problem readSceneString(const std::string &yaml, const std::string &sourceName, const SceneOverrides &overrides,
                            SceneLocations *locations)
    {
        return load(yaml, sourceName, overrides, locations);
    }

    Problem readSceneFile(const std::string &path, const SceneOverrides &overrides, SceneLocations *locations)
    {
        return load(readFile(path), path, overrides, locations);
    }

    std::vector<BuiltinScene> builtinScenes()
    {
        std::vector<BuiltinScene> scenes;
        for (const char *name : {"tower", "wall", "well", "pavilion", "handover_tower", "two_arm_stack"})
        {
            BuiltinScene s;
            s.name = name;
            s.path = resourceDirectory() + "/scenes/" + name + ".yaml";
            s.description = descriptionOf(s.path);
            scenes.push_back(s);
        }
        return scenes;
    }

    std::string resolveScenePath(const std::string &nameOrPath)
    {
        for (const BuiltinScene &s : builtinScenes())
            if (s.name == nameOrPath)
                return s.path;
        return nameOrPath;
    }
}  // namespace stamp::tamp
