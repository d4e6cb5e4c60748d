// SPDX-License-Identifier: BSD-3-Clause
// toolLine: a straight tool motion with the orientation kept (the lay-down move of a place).
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/RobotModel.h>
#include <stamp/scene/ToolLine.h>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace stamp::scene;

namespace
{
    std::shared_ptr<const RobotModel> load(const std::string &file)
    {
        return RobotModel::loadFile(std::string(STAMP_RESOURCE_DIR) + "/robots/" + file);
    }

    /** The mobile manipulator's tool pointing down at \a height (shoulder + elbow = pi). */
    Eigen::VectorXd toolDownAt(double height)
    {
        const double elevation = std::asin((height - 0.4) / 0.9);
        Eigen::VectorXd q(6);
        q << 0.3, -0.2, 0.4, M_PI / 2 - elevation, M_PI / 2 + elevation, 0.3;
        return q;
    }
}  // namespace

TEST(ToolLine, LiftsTheToolStraightUpWithItsOrientation)
{
    const auto mm = load("mobile_manipulator.urdf");
    const EndEffector &ee = mm->endEffector("vacuum");
    Kinematics kin(mm);
    const Eigen::VectorXd q0 = toolDownAt(0.3);
    kin.update(q0);
    const Eigen::Isometry3d X0 = kin.toolPose(ee);
    const Eigen::Vector3d lift(0.0, 0.0, 0.17);

    ToolLineOptions options;
    const auto line = toolLine(kin, ee, q0, lift, options);
    ASSERT_TRUE(line.has_value());
    ASSERT_EQ(line->size(), 10u);  // ceil(0.17 / 0.02) steps + the start
    EXPECT_EQ(line->front(), q0);
    for (std::size_t k = 0; k < line->size(); ++k)
    {
        const Eigen::VectorXd &q = (*line)[k];
        ASSERT_TRUE(mm->withinLimits(q)) << q.transpose();
        kin.update(q);
        const Eigen::Isometry3d X = kin.toolPose(ee);
        const Eigen::Vector3d expected = X0.translation() + (static_cast<double>(k) / 9.0) * lift;
        EXPECT_LT((X.translation() - expected).norm(), options.positionTolerance + 1e-12) << "waypoint " << k;
        EXPECT_LT(Eigen::AngleAxisd(X.linear() * X0.linear().transpose()).angle(), options.angleTolerance + 1e-12);
        if (k > 0)
        {
            // Small joint steps: the straight joint-space move between waypoints stays near the line.
            EXPECT_LT((q - (*line)[k - 1]).cwiseAbs().maxCoeff(), 0.1) << "waypoint " << k;
        }
    }
}

TEST(ToolLine, OutOfReachReturnsNothing)
{
    const auto mm = load("mobile_manipulator.urdf");
    const EndEffector &ee = mm->endEffector("vacuum");
    Kinematics kin(mm);
    // The arm reaches 1.9 m with the tool pointing up and less with it pointing down: 2 m higher is
    // out of reach whatever the base does.
    EXPECT_FALSE(toolLine(kin, ee, toolDownAt(1.0), Eigen::Vector3d(0.0, 0.0, 2.0)).has_value());
}

TEST(ToolLine, RejectsBadInput)
{
    const auto mm = load("mobile_manipulator.urdf");
    const EndEffector &ee = mm->endEffector("vacuum");
    Kinematics kin(mm);
    EXPECT_THROW(toolLine(kin, ee, Eigen::VectorXd::Zero(3), Eigen::Vector3d::UnitZ()), std::invalid_argument);
    ToolLineOptions bad;
    bad.stepLength = 0.0;
    EXPECT_THROW(toolLine(kin, ee, toolDownAt(0.5), Eigen::Vector3d::UnitZ(), bad), std::invalid_argument);
}
