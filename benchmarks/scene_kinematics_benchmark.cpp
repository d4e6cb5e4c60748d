// SPDX-License-Identifier: BSD-3-Clause
// Robot-model microbenchmarks (issue 3): forward kinematics of all links of the 10-DoF iiwa mobile
// manipulator (3 base + 7 arm joints; target <= 2 us median in Release), one 6 x 10 tool Jacobian,
// and, for scale, a full self-collision check.
//
//   scene_kinematics_benchmark --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/RobotModel.h>
#include <stamp/scene/SelfCollision.h>

#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

using namespace stamp::scene;

namespace
{
    std::shared_ptr<const RobotModel> loadRobot(const std::string &file)
    {
        return RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/" + file);
    }

    // Distinct configurations, so the benchmark does not measure one cached case.
    std::vector<Eigen::VectorXd> configurations(const RobotModel &model, std::size_t count)
    {
        std::mt19937_64 rng(1);
        std::vector<Eigen::VectorXd> qs;
        for (std::size_t i = 0; i < count; ++i)
        {
            Eigen::VectorXd q(model.dof());
            for (int k = 0; k < model.dof(); ++k)
                q[k] = std::uniform_real_distribution<double>(model.lowerLimits()[k], model.upperLimits()[k])(rng);
            qs.push_back(q);
        }
        return qs;
    }

    void BM_ForwardKinematics(benchmark::State &state, const std::string &file)
    {
        const auto model = loadRobot(file);
        Kinematics kin(model);
        const auto qs = configurations(*model, 64);
        std::size_t i = 0;
        for (auto _ : state)
        {
            kin.update(qs[i++ & 63]);
            benchmark::DoNotOptimize(kin.linkPoses().back().translation().data());
            benchmark::ClobberMemory();
        }
        state.counters["dof"] = model->dof();
        state.counters["links"] = static_cast<double>(model->links().size());
    }

    void BM_ToolJacobian(benchmark::State &state, const std::string &file)
    {
        const auto model = loadRobot(file);
        Kinematics kin(model);
        const EndEffector &ee = model->endEffectors().front();
        kin.update(model->home());
        Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model->dof());
        for (auto _ : state)
        {
            kin.toolJacobian(ee, J);
            benchmark::DoNotOptimize(J.data());
            benchmark::ClobberMemory();
        }
    }

    void BM_ForwardKinematicsAndJacobian(benchmark::State &state, const std::string &file)
    {
        const auto model = loadRobot(file);
        Kinematics kin(model);
        const EndEffector &ee = model->endEffectors().front();
        const auto qs = configurations(*model, 64);
        Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model->dof());
        std::size_t i = 0;
        for (auto _ : state)
        {
            kin.update(qs[i++ & 63]);
            kin.toolJacobian(ee, J);
            benchmark::DoNotOptimize(J.data());
            benchmark::ClobberMemory();
        }
    }

    void BM_SelfCollision(benchmark::State &state, const std::string &file)
    {
        const auto model = loadRobot(file);
        Kinematics kin(model);
        const SelfCollisionChecker checker(*model);
        const auto qs = configurations(*model, 64);
        std::size_t i = 0;
        for (auto _ : state)
        {
            kin.update(qs[i++ & 63]);
            benchmark::DoNotOptimize(checker.inSelfCollision(kin));
        }
        state.counters["pairs"] = static_cast<double>(model->selfCollisionPairs().size());
    }

    void BM_LoadModel(benchmark::State &state, const std::string &file)
    {
        for (auto _ : state)
            benchmark::DoNotOptimize(loadRobot(file).get());
    }
}  // namespace

BENCHMARK_CAPTURE(BM_ForwardKinematics, iiwa_mobile_10dof, std::string("iiwa_mobile.urdf"));
BENCHMARK_CAPTURE(BM_ToolJacobian, iiwa_mobile_6x10, std::string("iiwa_mobile.urdf"));
BENCHMARK_CAPTURE(BM_ForwardKinematicsAndJacobian, iiwa_mobile, std::string("iiwa_mobile.urdf"));
BENCHMARK_CAPTURE(BM_ForwardKinematics, mobile_manipulator_6dof, std::string("mobile_manipulator.urdf"));
BENCHMARK_CAPTURE(BM_ForwardKinematics, panda_7dof, std::string("panda.urdf"));
BENCHMARK_CAPTURE(BM_SelfCollision, iiwa_mobile, std::string("iiwa_mobile.urdf"));
BENCHMARK_CAPTURE(BM_SelfCollision, panda, std::string("panda.urdf"));
BENCHMARK_CAPTURE(BM_LoadModel, iiwa_mobile_with_1000_sample_pairs, std::string("iiwa_mobile.urdf"))
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
