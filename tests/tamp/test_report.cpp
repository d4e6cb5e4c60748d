// SPDX-License-Identifier: BSD-3-Clause
// schedule.svg and report.html on a hand-built two-robot plan with a handover: the chart's lanes,
// bars and handover links, well-formed XML, the playback data's frames, bodies and poses checked
// against forward kinematics and the carried-part rule, and the page's embedded pieces.
#include <stamp/tamp/Report.h>

#include <stamp/scene/Kinematics.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

using namespace stamp;
using namespace stamp::tamp;
using scene::PartPhase;
using scene::TaskKind;

namespace
{
    Eigen::Isometry3d pose(double x, double y, double z, double yaw = 0.0)
    {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        return X;
    }

    Eigen::VectorXd config(double x, double y, double yaw, double shoulder, double elbow, double wrist)
    {
        Eigen::VectorXd q(6);
        q << x, y, yaw, shoulder, elbow, wrist;
        return q;
    }

    /** Two mobile manipulators: mm1 picks part 0 and hands it to mm2, which places and retracts;
        part 1 (a name that needs escaping) never moves. Kinematically plausible, not validated:
        the report draws what it is given. */
    struct Fixture
    {
        Problem problem;
        Plan plan;
        Eigen::Isometry3d X_ee_part1 = pose(0.0, 0.0, 0.1);
        Eigen::Isometry3d X_ee_part2 = pose(0.02, 0.0, 0.1, 1.5707963);

        Fixture()
        {
            problem.name = "handover <test>";
            problem.robots.push_back(makeRobot("mm1", "mobile_manipulator"));
            problem.robots.push_back(makeRobot("mm2", "mobile_manipulator"));
            problem.robots[0].q_initial = config(-1.5, 0.0, 0.0, 0.3, 1.2, 0.0);
            problem.robots[1].q_initial = config(1.5, 0.0, 3.14159, 0.3, 1.2, 0.0);
            for (const char *name : {"brick_00", "beam <&> \"1\""})
            {
                Part part;
                part.name = name;
                part.id = problem.building.parts.size();
                part.shape = scene::Shape::box(Eigen::Vector3d(0.5, 0.25, 0.15));
                part.X_world_start = pose(-2.5, 0.5 + static_cast<double>(part.id), 0.075);
                part.X_world_goal = pose(2.5, 0.0, 0.075);
                problem.building.parts.push_back(part);
            }
            StaticBody stand;
            stand.name = "stand";
            stand.shapes.push_back({scene::Shape::cylinder(0.1, 0.5), pose(0.0, 0.0, 0.25)});
            stand.X_world_body = pose(0.0, 2.0, 0.0);
            problem.statics.push_back(stand);

            scene::Trajectory t1;
            t1.times = {0.0, 2.0, 3.0, 5.0};
            t1.positions = {problem.robots[0].q_initial, config(-1.8, 0.4, 2.5, 0.8, 1.6, 0.3),
                            config(-0.4, 0.0, 0.0, 0.6, 1.4, 0.0), config(-1.0, -0.5, -0.5, 0.3, 1.2, 0.0)};
            scene::Trajectory t2;
            t2.times = {0.0, 3.0, 4.5, 6.0};
            t2.positions = {problem.robots[1].q_initial, config(0.4, 0.0, 3.14159, 0.6, 1.4, 0.0),
                            config(1.8, 0.2, 0.3, 0.9, 1.5, -0.2), config(1.4, 0.2, 0.3, 0.3, 1.2, 0.0)};
            plan.robotTrajectories = {t1, t2};

            PartPhase rest0;
            rest0.X_world_part = problem.building.parts[0].X_world_start;
            PartPhase carried1;
            carried1.start = 2.0;
            carried1.mode = PartPhase::Mode::Carried;
            carried1.robot = 0;
            carried1.X_ee_part = X_ee_part1;
            PartPhase carried2 = carried1;
            carried2.start = 3.0;
            carried2.robot = 1;
            carried2.X_ee_part = X_ee_part2;
            PartPhase placed;
            placed.start = 4.5;
            placed.X_world_part = problem.building.parts[0].X_world_goal;
            PartPhase rest1;
            rest1.X_world_part = problem.building.parts[1].X_world_start;
            plan.partPhases = {{rest0, carried1, carried2, placed}, {rest1}};

            plan.tasks = {{0, 0, TaskKind::Pick, 0.0, 2.0},         {0, 0, TaskKind::HandoverGive, 2.0, 3.0},
                          {0, 1, TaskKind::HandoverTake, 0.0, 3.0}, {0, 1, TaskKind::Place, 3.0, 4.5},
                          {0, 1, TaskKind::Retract, 4.5, 6.0},      {0, 0, TaskKind::Retract, 3.0, 5.0}};
            plan.placementOrder = {0};
            plan.metrics.makespan = 4.5;
            plan.metrics.totalSeconds = 1.25;
            plan.metrics.busyFraction = {0.8, 0.9};
        }
    };

    std::size_t count(const std::string &text, const std::string &what)
    {
        std::size_t n = 0;
        for (std::size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1))
            ++n;
        return n;
    }

    /** A small well-formedness check: tags balance, attributes are quoted, '&' only starts
        entities, '<' never appears in text or attribute values, one root element. Returns an
        empty string when fine, else what is wrong. */
    std::string xmlProblem(const std::string &xml)
    {
        std::vector<std::string> open;
        int roots = 0;
        const auto entityOk = [&](std::size_t amp) {
            const std::size_t semi = xml.find(';', amp);
            if (semi == std::string::npos || semi - amp > 8)
                return false;
            const std::string name = xml.substr(amp + 1, semi - amp - 1);
            return name == "amp" || name == "lt" || name == "gt" || name == "quot" || name == "apos" ||
                   (name.size() > 1 && name[0] == '#');
        };
        std::size_t i = 0;
        while (i < xml.size())
        {
            if (xml[i] == '&' && !entityOk(i))
                return "bare '&' at " + std::to_string(i);
            if (xml[i] != '<')
            {
                ++i;
                continue;
            }
            if (xml.compare(i, 4, "<!--") == 0)
            {
                const std::size_t end = xml.find("-->", i);
                if (end == std::string::npos)
                    return "unclosed comment";
                i = end + 3;
                continue;
            }
            const bool closing = i + 1 < xml.size() && xml[i + 1] == '/';
            std::size_t j = i + (closing ? 2 : 1);
            const std::size_t nameStart = j;
            while (j < xml.size() && (std::isalnum(static_cast<unsigned char>(xml[j])) || xml[j] == '-' ||
                                      xml[j] == ':' || xml[j] == '_'))
                ++j;
            const std::string name = xml.substr(nameStart, j - nameStart);
            if (name.empty())
                return "bad tag at " + std::to_string(i);
            // Attributes: name="value" pairs.
            while (j < xml.size() && xml[j] != '>' && xml[j] != '/')
            {
                if (std::isspace(static_cast<unsigned char>(xml[j])))
                {
                    ++j;
                    continue;
                }
                const std::size_t eq = xml.find('=', j);
                if (eq == std::string::npos || eq + 1 >= xml.size() || xml[eq + 1] != '"')
                    return "unquoted attribute in <" + name + ">";
                const std::size_t close = xml.find('"', eq + 2);
                if (close == std::string::npos)
                    return "unterminated attribute in <" + name + ">";
                for (std::size_t k = eq + 2; k < close; ++k)
                {
                    if (xml[k] == '<')
                        return "'<' in an attribute of <" + name + ">";
                    if (xml[k] == '&' && !entityOk(k))
                        return "bare '&' in an attribute of <" + name + ">";
                }
                j = close + 1;
            }
            if (j >= xml.size())
                return "unterminated tag <" + name + ">";
            const bool selfClosing = xml[j] == '/';
            if (selfClosing && (j + 1 >= xml.size() || xml[j + 1] != '>'))
                return "bad '/' in <" + name + ">";
            i = j + (selfClosing ? 2 : 1);
            if (closing)
            {
                if (open.empty() || open.back() != name)
                    return "</" + name + "> closes " +
                           (open.empty() ? std::string("nothing") : "<" + open.back() + ">");
                open.pop_back();
            }
            else if (!selfClosing)
            {
                if (open.empty())
                    ++roots;
                open.push_back(name);
            }
            else if (open.empty())
                ++roots;
        }
        if (!open.empty())
            return "<" + open.back() + "> never closed";
        if (roots != 1)
            return std::to_string(roots) + " root elements";
        return "";
    }

    double attribute(const std::string &xml, const std::string &name)
    {
        const std::size_t pos = xml.find(" " + name + "=\"");
        if (pos == std::string::npos)
            throw std::runtime_error("no attribute " + name);
        return std::stod(xml.substr(pos + name.size() + 3));
    }

    /** The rect elements of class `task <kind>` with their x and width. */
    std::vector<std::pair<double, double>> bars(const std::string &svg, const std::string &kind)
    {
        std::vector<std::pair<double, double>> out;
        const std::string tag = "<rect class=\"task " + kind + "\"";
        for (std::size_t pos = svg.find(tag); pos != std::string::npos; pos = svg.find(tag, pos + 1))
        {
            const std::string element = svg.substr(pos, svg.find('>', pos) - pos);
            out.emplace_back(attribute(element, "x"), attribute(element, "width"));
        }
        return out;
    }

    Eigen::VectorXd interpolate(const scene::Trajectory &trajectory, double t)
    {
        if (t <= trajectory.times.front())
            return trajectory.positions.front();
        for (std::size_t i = 1; i < trajectory.times.size(); ++i)
            if (t <= trajectory.times[i])
            {
                const double u = (t - trajectory.times[i - 1]) / (trajectory.times[i] - trajectory.times[i - 1]);
                return (1.0 - u) * trajectory.positions[i - 1] + u * trajectory.positions[i];
            }
        return trajectory.positions.back();
    }

    /** A body's key poses: running sums of the integer differences, times the unit. */
    std::vector<double> keyPoses(const nlohmann::json &body, double unit)
    {
        std::vector<double> poses;
        long long sum[7] = {0, 0, 0, 0, 0, 0, 0};
        for (std::size_t i = 0; i < body.at("poses").size(); ++i)
        {
            sum[i % 7] += body.at("poses")[i].get<long long>();
            poses.push_back(static_cast<double>(sum[i % 7]) * unit);
        }
        return poses;
    }

    /** A body's world pose at frame k, decoded from its keys as the page does (lerp + slerp). */
    Eigen::Isometry3d decode(const nlohmann::json &body, std::size_t k, double frameRate, double endTime)
    {
        const auto &keys = body.at("keys");
        const std::vector<double> poses = keyPoses(body, 1e-4);
        const auto at = [&](std::size_t i) {
            Eigen::Vector3d p(poses[7 * i], poses[7 * i + 1], poses[7 * i + 2]);
            Eigen::Quaterniond q(poses[7 * i + 6], poses[7 * i + 3], poses[7 * i + 4], poses[7 * i + 5]);
            return std::make_pair(p, q.normalized());
        };
        const double t = std::min(static_cast<double>(k) / frameRate, endTime);
        std::size_t i = 0;
        while (i + 1 < keys.size() && keys[i + 1].get<std::size_t>() <= k)
            ++i;
        auto [p, q] = at(i);
        if (i + 1 < keys.size())
        {
            const double ta = std::min(keys[i].get<double>() / frameRate, endTime);
            const double tb = std::min(keys[i + 1].get<double>() / frameRate, endTime);
            const double u = tb > ta ? (t - ta) / (tb - ta) : 0.0;
            const auto [pb, qb] = at(i + 1);
            p = (1.0 - u) * p + u * pb;
            q = q.slerp(u, qb);
        }
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.linear() = q.toRotationMatrix();
        X.translation() = p;
        return X;
    }

    double rotationError(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b)
    {
        return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle();
    }

    const nlohmann::json &bodyNamed(const nlohmann::json &data, const std::string &name)
    {
        for (const auto &body : data.at("bodies"))
            if (body.at("name") == name)
                return body;
        throw std::runtime_error("no body " + name);
    }
}  // namespace

TEST(Report, ScheduleHasOneLanePerRobotAndOneBarPerTask)
{
    const Fixture f;
    const std::string svg = scheduleSvg(f.problem, f.plan);
    EXPECT_EQ(xmlProblem(svg), "") << svg;
    EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
    EXPECT_EQ(count(svg, "<rect class=\"lane\""), 2u);
    EXPECT_EQ(count(svg, "<rect class=\"task "), f.plan.tasks.size());
    EXPECT_EQ(bars(svg, "pick").size(), 1u);
    EXPECT_EQ(bars(svg, "place").size(), 1u);
    EXPECT_EQ(bars(svg, "retract").size(), 2u);
    EXPECT_EQ(bars(svg, "handover-give").size(), 1u);
    EXPECT_EQ(bars(svg, "handover-take").size(), 1u);
    EXPECT_EQ(count(svg, "<line class=\"handover\""), 1u);
    EXPECT_NE(svg.find(">mm1</text>"), std::string::npos);
    EXPECT_NE(svg.find(">mm2</text>"), std::string::npos);
    EXPECT_NE(svg.find("time [s]"), std::string::npos);
    // The escaped name of part 1 is fine; the raw one must not appear.
    EXPECT_EQ(svg.find("beam <&>"), std::string::npos);

    // Bars span [start, end] on the axis the root element declares.
    const double x0 = attribute(svg, "data-x0");
    const double scale = attribute(svg, "data-scale");
    EXPECT_GT(scale, 0.0);
    const auto place = bars(svg, "place").front();
    EXPECT_NEAR(place.first, x0 + scale * 3.0, 1e-3);
    EXPECT_NEAR(place.second, scale * 1.5, 1e-3);
    // The handover line stands at the take's end time, between the two lanes.
    const std::size_t h = svg.find("<line class=\"handover\"");
    const std::string line = svg.substr(h, svg.find('>', h) - h);
    EXPECT_NEAR(attribute(line, "x1"), x0 + scale * 3.0, 1e-3);
    EXPECT_NE(attribute(line, "y1"), attribute(line, "y2"));
    // Part names go into bars wide enough for them: the 2 s pick bar holds "brick_00".
    EXPECT_NE(svg.find("class=\"label\""), std::string::npos);
    EXPECT_NE(svg.find(">brick_00</text>"), std::string::npos);

    // A robot on standby is labelled so.
    EXPECT_EQ(svg.find("(standby)"), std::string::npos);
    Problem standby = f.problem;
    standby.robots[1].standby = true;
    const std::string marked = scheduleSvg(standby, f.plan);
    EXPECT_NE(marked.find(">mm2 (standby)</text>"), std::string::npos);
    EXPECT_NE(marked.find(">mm1</text>"), std::string::npos);
}

TEST(Report, ScheduleChecksTheXmlChecker)
{
    // The checker itself must catch what it is there to catch.
    EXPECT_NE(xmlProblem("<svg><g></svg>"), "");
    EXPECT_NE(xmlProblem("<svg a=1></svg>"), "");
    EXPECT_NE(xmlProblem("<svg>a & b</svg>"), "");
    EXPECT_NE(xmlProblem("<svg></svg><svg></svg>"), "");
    EXPECT_EQ(xmlProblem("<svg a=\"1\"><g/><text>&lt;&amp;</text></svg>"), "");
}

TEST(Report, ScheduleRejectsUnknownRobotOrPart)
{
    Fixture f;
    f.plan.tasks.push_back({0, 7, TaskKind::Pick, 0.0, 1.0});
    EXPECT_THROW(scheduleSvg(f.problem, f.plan), std::invalid_argument);
    f.plan.tasks.back() = {9, 0, TaskKind::Pick, 0.0, 1.0};
    EXPECT_THROW(scheduleSvg(f.problem, f.plan), std::invalid_argument);
}

TEST(Report, DataHasEveryFrameAndBody)
{
    const Fixture f;
    ReportOptions options;
    options.frameRate = 10.0;
    const nlohmann::json data = nlohmann::json::parse(reportDataJson(f.problem, f.plan, options));
    const double endTime = f.plan.endTime();
    ASSERT_DOUBLE_EQ(endTime, 6.0);
    EXPECT_EQ(data.at("frames").get<std::size_t>(), 61u);
    EXPECT_DOUBLE_EQ(data.at("endTime").get<double>(), endTime);
    EXPECT_EQ(data.at("title"), "stamp: handover <test>");
    EXPECT_DOUBLE_EQ(data.at("poseUnit").get<double>(), 1e-4);

    std::size_t links = 0;
    for (const scene::Link &link : f.problem.robots[0].model->links())
        links += link.hasGeometry() ? 1 : 0;
    ASSERT_GT(links, 2u);
    std::map<std::string, std::size_t> kinds;
    for (const auto &body : data.at("bodies"))
    {
        ++kinds[body.at("kind").get<std::string>()];
        const auto &keys = body.at("keys");
        ASSERT_FALSE(keys.empty());
        EXPECT_EQ(keys.front(), 0);
        EXPECT_LE(keys.back().get<std::size_t>(), 60u);
        EXPECT_EQ(body.at("poses").size(), 7 * keys.size()) << body.at("name");
        EXPECT_FALSE(body.at("shapes").empty()) << body.at("name");
    }
    EXPECT_EQ(kinds["robot"], 2 * links);
    EXPECT_EQ(kinds["part"], 2u);
    EXPECT_EQ(kinds["static"], 1u);
    EXPECT_EQ(kinds["ground"], 1u);

    // Moving bodies keep their last frame; bodies at rest thin down to the first and last key.
    EXPECT_EQ(bodyNamed(data, "mm1/wrist_link").at("keys").back(), 60);
    EXPECT_EQ(bodyNamed(data, "beam <&> \"1\"").at("keys").size(), 2u);
    EXPECT_EQ(bodyNamed(data, "stand").at("keys").size(), 1u);
    // The stand's cylinder keeps its offset in the body frame.
    const auto &cylinder = bodyNamed(data, "stand").at("shapes")[0];
    EXPECT_EQ(cylinder.at("type"), "cylinder");
    EXPECT_DOUBLE_EQ(cylinder.at("pose")[2].get<double>(), 0.25);

    // Part states: waiting, carried from the pick at 2 s, placed at 4.5 s.
    EXPECT_EQ(bodyNamed(data, "brick_00").at("states"), nlohmann::json::parse("[[0,0],[2,1],[4.5,2]]"));
    EXPECT_EQ(bodyNamed(data, "beam <&> \"1\"").at("states"), nlohmann::json::parse("[[0,0]]"));
}

TEST(Report, DataPosesMatchForwardKinematicsAndTheCarriedPartRule)
{
    const Fixture f;
    ReportOptions options;
    options.frameRate = 10.0;
    const nlohmann::json data = nlohmann::json::parse(reportDataJson(f.problem, f.plan, options));
    const double endTime = data.at("endTime").get<double>();
    const std::size_t frames = data.at("frames").get<std::size_t>();

    // Every link of every robot at every frame, as the page decodes the keys.
    double worstPosition = 0.0;
    double worstAngle = 0.0;
    for (std::size_t r = 0; r < f.problem.robots.size(); ++r)
    {
        const RobotSetup &robot = f.problem.robots[r];
        scene::Kinematics kinematics(robot.model, robot.X_world_base);
        for (std::size_t k = 0; k < frames; ++k)
        {
            kinematics.update(interpolate(f.plan.robotTrajectories[r], std::min(k / 10.0, endTime)));
            for (std::size_t l = 0; l < robot.model->links().size(); ++l)
            {
                const scene::Link &link = robot.model->links()[l];
                if (!link.hasGeometry())
                    continue;
                const Eigen::Isometry3d X = decode(bodyNamed(data, robot.name + "/" + link.name), k, 10.0, endTime);
                const Eigen::Isometry3d &expected = kinematics.linkPose(static_cast<int>(l));
                worstPosition = std::max(worstPosition, (X.translation() - expected.translation()).norm());
                worstAngle = std::max(worstAngle, rotationError(X, expected));
            }
        }
    }
    // Within the thinning tolerances (1 mm, 2 mrad) plus the 4-decimal rounding.
    EXPECT_LT(worstPosition, 1.3e-3);
    EXPECT_LT(worstAngle, 2.5e-3);
    EXPECT_GT(worstPosition, 0.0);  // the keys are thinned, not every frame stored

    // The carried part at a chosen frame: 2.5 s (held by mm1) and 3.8 s (held by mm2).
    const nlohmann::json &brick = bodyNamed(data, "brick_00");
    const scene::EndEffector &ee = f.problem.robots[0].model->endEffector("vacuum");
    for (const auto &[k, r, X_ee_part] : {std::make_tuple(25, 0, f.X_ee_part1), std::make_tuple(38, 1, f.X_ee_part2)})
    {
        scene::Kinematics kinematics(f.problem.robots[static_cast<std::size_t>(r)].model);
        kinematics.update(interpolate(f.plan.robotTrajectories[static_cast<std::size_t>(r)], k / 10.0));
        const Eigen::Isometry3d expected = kinematics.toolPose(ee) * X_ee_part;
        const Eigen::Isometry3d X = decode(brick, static_cast<std::size_t>(k), 10.0, endTime);
        EXPECT_LT((X.translation() - expected.translation()).norm(), 1.3e-3) << "frame " << k;
        EXPECT_LT(rotationError(X, expected), 2.5e-3) << "frame " << k;
    }
    // Before the pick it rests at its start, after the place at its goal.
    EXPECT_LT((decode(brick, 10, 10.0, endTime).translation() - f.problem.building.parts[0].X_world_start.translation())
                  .norm(),
              1e-4);
    EXPECT_LT((decode(brick, 55, 10.0, endTime).translation() - f.problem.building.parts[0].X_world_goal.translation())
                  .norm(),
              1e-4);
}

TEST(Report, ZeroToleranceKeepsEveryMovingFrame)
{
    const Fixture f;
    ReportOptions options;
    options.frameRate = 5.0;
    options.positionTolerance = 0.0;
    options.angleTolerance = 0.0;
    const nlohmann::json exact = nlohmann::json::parse(reportDataJson(f.problem, f.plan, options));
    EXPECT_EQ(exact.at("frames"), 31);
    // mm2's wrist moves nonlinearly until the end: all frames stay; mm1 stops at 5 s, so its
    // frames after that repeat and go.
    EXPECT_EQ(bodyNamed(exact, "mm2/wrist_link").at("keys").size(), 31u);
    EXPECT_EQ(bodyNamed(exact, "mm1/wrist_link").at("keys").size(), 27u);
    // The resting part still collapses.
    EXPECT_EQ(bodyNamed(exact, "beam <&> \"1\"").at("keys").size(), 2u);
}

TEST(Report, DataRejectsPlansThatDoNotFit)
{
    Fixture f;
    ReportOptions options;
    options.frameRate = 0.0;
    EXPECT_THROW(reportDataJson(f.problem, f.plan, options), std::invalid_argument);
    options.frameRate = 10.0;
    options.positionTolerance = -1.0;
    EXPECT_THROW(reportDataJson(f.problem, f.plan, options), std::invalid_argument);
    Plan fewer = f.plan;
    fewer.robotTrajectories.pop_back();
    EXPECT_THROW(reportDataJson(f.problem, fewer), std::invalid_argument);
    Plan wrongSize = f.plan;
    wrongSize.robotTrajectories[0].positions[1] = Eigen::VectorXd::Zero(3);
    EXPECT_THROW(reportDataJson(f.problem, wrongSize), std::invalid_argument);
    Plan badCarrier = f.plan;
    badCarrier.partPhases[0][1].robot = 5;
    EXPECT_THROW(reportDataJson(f.problem, badCarrier), std::invalid_argument);
}

TEST(Report, HtmlEmbedsThreeDataChartAndMetrics)
{
    const Fixture f;
    if (!reportAvailable())
    {
        try
        {
            reportHtml(f.problem, f.plan);
            FAIL() << "reportHtml must throw without three.js";
        }
        catch (const std::runtime_error &e)
        {
            EXPECT_EQ(std::string(e.what()).rfind("built without three.js: ", 0), 0u) << e.what();
        }
        GTEST_SKIP() << "built without three.js: " << reportThreeVersion();
    }
    EXPECT_EQ(reportThreeVersion(), "0.170.0");
    ReportOptions options;
    options.title = "Report <one>";
    const std::string html = reportHtml(f.problem, f.plan, options);
    EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
    EXPECT_EQ(html.find("{{"), std::string::npos);
    EXPECT_NE(html.find("<title>Report &lt;one&gt;</title>"), std::string::npos);
    // three.js with its licence header, and the orbit controls.
    EXPECT_NE(html.find(" * Copyright 2010-2024 Three.js Authors\n * SPDX-License-Identifier: MIT"), std::string::npos);
    EXPECT_NE(html.find("const t=\"170\""), std::string::npos);
    EXPECT_NE(html.find("class OrbitControls extends Controls"), std::string::npos);
    // The playback data exactly as reportDataJson gives it, in its script element.
    const std::string open = "<script type=\"application/json\" id=\"stamp-data\">";
    const std::size_t begin = html.find(open);
    ASSERT_NE(begin, std::string::npos);
    const std::size_t end = html.find("</script>", begin);
    EXPECT_EQ(html.substr(begin + open.size(), end - begin - open.size()), reportDataJson(f.problem, f.plan, options));
    // Nothing embedded closes a script element early: every "</script>" ends one of the page's five.
    EXPECT_EQ(count(html, "</script>"), 5u);
    EXPECT_EQ(count(html, "<script"), 5u);
    // The chart inline, the metrics panel, the controls.
    EXPECT_NE(html.find(scheduleSvg(f.problem, f.plan)), std::string::npos);
    EXPECT_NE(html.find("<th>makespan</th><td>4.5 s</td>"), std::string::npos);
    EXPECT_NE(html.find("<th>busy mm2</th><td>90 %</td>"), std::string::npos);
    EXPECT_NE(html.find("id=\"time\" type=\"range\" min=\"0\" max=\"6\""), std::string::npos);
    for (const char *speed : {"\"0.5\"", "\"1\"", "\"2\"", "\"5\"", "\"10\""})
        EXPECT_NE(html.find(std::string("<option value=") + speed), std::string::npos) << speed;
}
