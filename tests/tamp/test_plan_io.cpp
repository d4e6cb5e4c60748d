// SPDX-License-Identifier: BSD-3-Clause
// plan.json and trajectories.csv: a planned problem round-trips exactly (same text, same
// validator verdict), a tampered plan is caught after reading, bad files name file and JSON path.
#include <stamp/tamp/PlanResultIO.h>
#include <stamp/tamp/SceneCheck.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <ompl/util/Console.h>

#include <algorithm>
#include <map>
#include <cmath>
#include <sstream>

using namespace stamp::tamp;

namespace
{
    const char *kTwoSlabs = R"(name: two_slabs
building:
  parts:
    - {name: a, box: [0.4, 0.2, 0.07], goal: {xyz: [0, 0, 0.035]}}
    - {name: b, box: [0.4, 0.2, 0.07], goal: {xyz: [0, 0, 0.105], rpy: [0, 0, 1.5707963267948966]}}
supply:
  spiral: {base_radius: 2.2}
robots:
  - type: mobile_manipulator
    ring: {radius: 1.4}
)";

    class PlanIO : public ::testing::Test
    {
    protected:
        static void SetUpTestSuite()
        {
            ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
            problem_ = new Problem(loadSceneString(kTwoSlabs, "two_slabs.yaml"));
            PlannerOptions options;
            options.seed = 4;
            options.budgets.timeLimit = 120.0;
            result_ = new PlanResult(plan(*problem_, options));
            run_ = new RunInfo(makeRunInfo("two_slabs", options));
        }
        static void TearDownTestSuite()
        {
            delete problem_;
            delete result_;
            delete run_;
        }
        static std::string written(const Problem &problem, const PlanResult &result)
        {
            std::ostringstream s;
            writePlanJson(s, problem, result, *run_);
            return s.str();
        }

        static Problem *problem_;
        static PlanResult *result_;
        static RunInfo *run_;
    };
    Problem *PlanIO::problem_ = nullptr;
    PlanResult *PlanIO::result_ = nullptr;
    RunInfo *PlanIO::run_ = nullptr;
}  // namespace

TEST_F(PlanIO, RoundTripGivesTheSameTextAndVerdict)
{
    ASSERT_TRUE(result_->solved()) << result_->message;
    const std::string first = written(*problem_, *result_);
    const PlanFile file = readPlanJsonString(first, "plan.json");
    EXPECT_EQ(file.status, "solved");
    EXPECT_EQ(file.run.method, "stamp");
    EXPECT_EQ(file.run.seed, 4u);
    EXPECT_EQ(file.run.scene, "two_slabs");
    // The options that decide the plan come back with it (the robot order among them).
    const auto order = std::find_if(file.run.options.begin(), file.run.options.end(),
                                    [](const auto &option) { return option.first == "robot_order"; });
    ASSERT_NE(order, file.run.options.end());
    ASSERT_TRUE(std::holds_alternative<std::string>(order->second));
    EXPECT_EQ(std::get<std::string>(order->second), "readiness");

    // Every number comes back bit-identical.
    ASSERT_EQ(file.plan.robotTrajectories.size(), 1u);
    const auto &a = result_->plan.robotTrajectories[0], &b = file.plan.robotTrajectories[0];
    EXPECT_EQ(a.times, b.times);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t k = 0; k < a.positions.size(); ++k)
        ASSERT_EQ(a.positions[k], b.positions[k]) << "point " << k;
    EXPECT_EQ(file.plan.placementOrder, result_->plan.placementOrder);
    EXPECT_EQ(file.plan.tasks.size(), result_->plan.tasks.size());
    EXPECT_EQ(file.plan.metrics.makespan, result_->plan.metrics.makespan);
    EXPECT_EQ(file.problem.robots[0].initialConfiguration(), problem_->robots[0].initialConfiguration());
    EXPECT_TRUE(file.problem.building.parts[1].X_world_goal.isApprox(problem_->building.parts[1].X_world_goal, 0.0));

    // Writing what was read gives the same text.
    PlanResult again;
    again.status = PlanStatus::Solved;
    again.message = result_->message;
    again.validation = result_->validation;
    again.plan = file.plan;
    EXPECT_EQ(written(file.problem, again), first);
    EXPECT_FALSE(file.problem.robots[0].standby);
    EXPECT_EQ(first.find("\"standby\""), std::string::npos);  // written only when true

    // A robot on standby stays on standby.
    Problem standby = *problem_;
    standby.robots[0].standby = true;
    EXPECT_TRUE(readPlanJsonString(written(standby, *result_), "plan.json").problem.robots[0].standby);

    // The validator says the same about both.
    const ValidationReport original = validatePlan(*problem_, result_->plan);
    const ValidationReport reread = validatePlan(file.problem, file.plan);
    EXPECT_TRUE(original.ok) << original.summary();
    EXPECT_EQ(reread.ok, original.ok) << reread.summary();
    EXPECT_EQ(reread.timesChecked, original.timesChecked);
}

TEST_F(PlanIO, TamperedPlanIsRejectedAfterReading)
{
    ASSERT_TRUE(result_->solved()) << result_->message;
    nlohmann::json j = nlohmann::json::parse(written(*problem_, *result_));
    // Move one intermediate trajectory point of the base by 3 m: far faster than the base's
    // 1 m/s over the neighbouring segments.
    auto &points = j["robots"][0]["points"];
    ASSERT_GE(points.size(), 3u);
    const std::size_t k = points.size() / 2;
    points[k]["positions"][0] = points[k]["positions"][0].get<double>() + 3.0;
    const PlanFile file = readPlanJsonString(j.dump(), "tampered.json");
    const ValidationReport report = validatePlan(file.problem, file.plan);
    EXPECT_FALSE(report.ok);
    ASSERT_FALSE(report.violations.empty());
    EXPECT_EQ(report.violations.front().kind, Violation::Kind::Velocity) << report.summary();
}

TEST_F(PlanIO, FilesWithTheRetiredRouteKeysStillRead)
{
    // Files written from 9b9a6e8 (2026-12-21) until the route-timed moves were removed carry
    // metrics.counts.route_timed_moves and the run options route_moves and window_yaw_samples:
    // they still read, with every count that stayed.
    ASSERT_TRUE(result_->solved()) << result_->message;
    nlohmann::json j = nlohmann::json::parse(written(*problem_, *result_));
    ASSERT_FALSE(j["metrics"]["counts"].contains("route_timed_moves"));
    ASSERT_FALSE(j["run"]["options"].contains("route_moves"));
    j["metrics"]["counts"]["route_timed_moves"] = 3;
    j["run"]["options"]["route_moves"] = false;
    j["run"]["options"]["window_yaw_samples"] = true;
    const PlanFile file = readPlanJsonString(j.dump(), "old_plan.json");
    EXPECT_EQ(file.plan.metrics.plannerIterations, result_->plan.metrics.plannerIterations);
    EXPECT_EQ(file.plan.metrics.keyframeSolves, result_->plan.metrics.keyframeSolves);
    EXPECT_TRUE(validatePlan(file.problem, file.plan).ok);
}

TEST_F(PlanIO, QuaternionOnlyPosesAreAccepted)
{
    ASSERT_TRUE(result_->solved()) << result_->message;
    nlohmann::json j = nlohmann::json::parse(written(*problem_, *result_));
    for (auto &part : j["problem"]["building"]["parts"])
    {
        part["start"].erase("rotation");
        part["goal"].erase("rotation");
    }
    const PlanFile file = readPlanJsonString(j.dump(), "plan.json");
    for (std::size_t p = 0; p < problem_->building.parts.size(); ++p)
        EXPECT_TRUE(
            file.problem.building.parts[p].X_world_goal.isApprox(problem_->building.parts[p].X_world_goal, 1e-12));
    EXPECT_TRUE(validatePlan(file.problem, file.plan).ok);
}

TEST_F(PlanIO, ReadingErrorsNameFileAndJsonPath)
{
    ASSERT_TRUE(result_->solved()) << result_->message;
    const std::string text = written(*problem_, *result_);
    auto errorOf = [](const std::string &t) -> std::string {
        try
        {
            readPlanJsonString(t, "p.json");
        }
        catch (const PlanFileError &e)
        {
            return e.what();
        }
        return "(read without error)";
    };
    EXPECT_EQ(errorOf("{\n  \"format\": \"stamp-plan\",\n  oops\n}").rfind("p.json:3: malformed JSON", 0), 0u)
        << errorOf("{\n  \"format\": \"stamp-plan\",\n  oops\n}");
    EXPECT_NE(errorOf("{\"format\": \"other\"}").find("/format"), std::string::npos);
    nlohmann::json j = nlohmann::json::parse(text);
    j["version"] = 2;
    EXPECT_NE(errorOf(j.dump()).find("/version: unsupported version 2"), std::string::npos) << errorOf(j.dump());

    j = nlohmann::json::parse(text);
    j["robots"][0]["points"][1]["positions"].erase(0);
    EXPECT_NE(errorOf(j.dump()).find("p.json: /robots/0/points/1/positions: expected an array of 6 numbers"),
              std::string::npos)
        << errorOf(j.dump());
    j = nlohmann::json::parse(text);
    j["schedule"][0]["robot"] = "nobody";
    EXPECT_NE(errorOf(j.dump()).find("/schedule/0/robot: no robot named 'nobody'"), std::string::npos);
    j = nlohmann::json::parse(text);
    j["metrics"]["threads"] = -3;
    EXPECT_NE(errorOf(j.dump()).find("/metrics/threads: expected a whole number in [1, 64]"), std::string::npos)
        << errorOf(j.dump());
    j["metrics"]["threads"] = 2.5;
    EXPECT_NE(errorOf(j.dump()).find("/metrics/threads: expected a whole number in [1, 64]"), std::string::npos);
    j = nlohmann::json::parse(text);
    j["parts"][0]["phases"][0].erase("pose");
    EXPECT_NE(errorOf(j.dump()).find("/parts/0/phases/0: missing key 'pose'"), std::string::npos);
    j = nlohmann::json::parse(text);
    // Not a resource model: the recorded URDF is used, and it is gone too.
    j["problem"]["robots"][0]["model"] = "r2d2";
    j["problem"]["robots"][0]["urdf"] = "/nonexistent/r2d2.urdf";
    EXPECT_NE(errorOf(j.dump()).find("/problem/robots/0/model: cannot load robot model 'r2d2'"), std::string::npos)
        << errorOf(j.dump());
    j = nlohmann::json::parse(text);
    j["problem"]["robots"][0]["model_digest"] = "fnv1a64:0000000000000000";
    EXPECT_NE(errorOf(j.dump()).find("/problem/robots/0/model_digest: robot model 'mobile_manipulator'"),
              std::string::npos)
        << errorOf(j.dump());
    j = nlohmann::json::parse(text);
    j["problem"]["robots"][0]["standby"] = "yes";
    EXPECT_NE(errorOf(j.dump()).find("/problem/robots/0/standby"), std::string::npos) << errorOf(j.dump());
    EXPECT_THROW(readPlanJson("/nonexistent/plan.json"), PlanFileError);
}

TEST_F(PlanIO, TrajectoriesCsvSamplesEveryJointAtTheStep)
{
    ASSERT_TRUE(result_->solved()) << result_->message;
    std::ostringstream s;
    writeTrajectoriesCsv(s, *problem_, result_->plan, 0.25);
    std::istringstream in(s.str());
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "t,mm1/base_x,mm1/base_y,mm1/base_yaw,mm1/shoulder,mm1/elbow,mm1/wrist");
    const stamp::scene::Trajectory &traj = result_->plan.robotTrajectories[0];
    const double end = traj.times.back();
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line))
    {
        std::vector<double> row;
        std::istringstream cells(line);
        std::string cell;
        while (std::getline(cells, cell, ','))
            row.push_back(std::stod(cell));
        ASSERT_EQ(row.size(), 7u) << line;
        rows.push_back(row);
    }
    const std::size_t steps = static_cast<std::size_t>(std::floor(end / 0.25 + 1e-9));
    const bool extra = static_cast<double>(steps) * 0.25 < end - 1e-9;
    ASSERT_EQ(rows.size(), steps + 1 + (extra ? 1 : 0));
    EXPECT_EQ(rows.front()[0], 0.0);
    EXPECT_EQ(rows.back()[0], end);
    for (std::size_t k = 0; k < rows.size(); ++k)
    {
        // Linear interpolation between the trajectory's points around the row's time.
        const double t = rows[k][0];
        if (!extra || k + 1 < rows.size())
        {
            EXPECT_DOUBLE_EQ(t, 0.25 * static_cast<double>(k));
        }
        std::size_t i = 0;
        while (i + 2 < traj.times.size() && traj.times[i + 1] < t)
            ++i;
        const double t0 = traj.times[i], t1 = traj.times[i + 1];
        const double a = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
        for (int j = 0; j < 6; ++j)
            EXPECT_NEAR(rows[k][static_cast<std::size_t>(j) + 1],
                        (1.0 - a) * traj.positions[i][j] + a * traj.positions[i + 1][j], 1e-9)
                << "t = " << t << " joint " << j;
    }
    EXPECT_THROW(writeTrajectoriesCsv(s, *problem_, result_->plan, 0.0), std::invalid_argument);
}

// Issue 27: a tiny step wrote trajectories.csv until the disk was full; now it is refused before
// the first row (and `stamp plan --csv-step` takes only [0.001, 60] s).
TEST_F(PlanIO, TrajectoriesCsvRefusesAStepThatFillsTheDisk)
{
    ASSERT_TRUE(result_->solved());
    std::ostringstream s;
    EXPECT_THROW(writeTrajectoriesCsv(s, *problem_, result_->plan, 1e-9), std::invalid_argument);
    EXPECT_EQ(s.str().find('\n', s.str().find('\n') + 1), std::string::npos);  // at most the header
    std::ostringstream fine;
    EXPECT_NO_THROW(writeTrajectoriesCsv(fine, *problem_, result_->plan, 1e-3));
}

// Issue 27: NUL bytes ("\u0000") in a plan file's names are rejected with the JSON path.
TEST_F(PlanIO, NulBytesInNamesAreRejected)
{
    ASSERT_TRUE(result_->solved());
    nlohmann::json j = nlohmann::json::parse(written(*problem_, *result_));
    j["problem"]["building"]["parts"][1]["name"] = std::string("b\0x", 3);
    try
    {
        readPlanJsonString(j.dump(), "plan.json");
        FAIL() << "a NUL byte was accepted";
    }
    catch (const PlanFileError &e)
    {
        EXPECT_EQ(e.pointer(), "/problem/building/parts/1/name");
        EXPECT_EQ(e.reason(), "holds a NUL byte");
    }
}

// Found by fuzz/fuzz_plan_reader (issue 27): a number too large for a double made nlohmann throw
// out_of_range, not parse_error; it escaped the reader and `stamp validate` said "failed" (exit 1).
TEST(PlanIOFuzzFindings, NumberTooLargeIsAPlanFileError)
{
    try
    {
        readPlanJsonString(R"({"format": "stamp-plan", "version": 1, "problem": {"contact_skin": 2.2e616}})",
                           "plan.json");
        FAIL() << "accepted";
    }
    catch (const PlanFileError &e)
    {
        EXPECT_NE(std::string(e.what()).find("plan.json: malformed JSON: "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("number overflow"), std::string::npos) << e.what();
    }
}

// Found by fuzz/fuzz_plan_reader (issue 27): a part id other than its index was read, and the
// validator's assembly graph then threw std::invalid_argument ("failed", exit 1).
TEST_F(PlanIO, PartIdsMustBeTheirIndex)
{
    ASSERT_TRUE(result_->solved());
    nlohmann::json j = nlohmann::json::parse(written(*problem_, *result_));
    j["problem"]["building"]["parts"][1]["id"] = 0;
    try
    {
        readPlanJsonString(j.dump(), "plan.json");
        FAIL() << "a wrong id was accepted";
    }
    catch (const PlanFileError &e)
    {
        EXPECT_EQ(e.pointer(), "/problem/building/parts/1/id");
        EXPECT_EQ(e.reason(), "expected 1 (a part's id is its index)");
    }
}

TEST(PlanIORunOptions, KeepTheirFlatKeysWithTheOptionsGrouped)
{
    // PlannerOptions' fields are grouped (budgets, search, postProcessing, parking), but plan.json
    // keeps the flat keys it always had, so older files and their readers need nothing new; each
    // key carries its field's value.
    PlannerOptions options;
    options.budgets.segmentIterations = 1234;
    options.search.waitLead = 7.5;
    options.postProcessing.smooth = false;
    options.parking.leaveDistance = 0.25;
    const RunInfo run = makeRunInfo("s", options);
    std::vector<std::string> keys;
    for (const auto &[key, value] : run.options)
        keys.push_back(key);
    const std::vector<std::string> expected = {"time_limit",
                                               "switch_timing",
                                               "fixed_period",
                                               "robot_order",
                                               "standby_in_reserve",
                                               "segment_iterations",
                                               "move_iterations",
                                               "range_scale",
                                               "collision_resolution",
                                               "yaw_sample_margin",
                                               "goal_solves_per_segment",
                                               "segment_horizon",
                                               "wait_lead",
                                               "arrival_improvement",
                                               "move_arrival_improvement",
                                               "place_from_above",
                                               "early_goal_times",
                                               "attempts_per_choice",
                                               "max_backtracks",
                                               "allow_handovers",
                                               "shortcut",
                                               "retime",
                                               "smooth",
                                               "leave_distance",
                                               "keyframe_max_restarts",
                                               "validation_time_step"};
    EXPECT_EQ(keys, expected);
    using OptionValue = decltype(RunInfo::options)::value_type::second_type;
    const std::map<std::string, OptionValue> values(run.options.begin(), run.options.end());
    const auto valueOf = [&](const std::string &key) { return values.at(key); };
    EXPECT_EQ(std::get<std::int64_t>(valueOf("segment_iterations")), 1234);
    EXPECT_EQ(std::get<double>(valueOf("wait_lead")), 7.5);
    EXPECT_FALSE(std::get<bool>(valueOf("smooth")));
    EXPECT_EQ(std::get<double>(valueOf("leave_distance")), 0.25);
}
