// A user's program on stamp::scene through the installed package: a two-link arm from URDF text,
// forward kinematics checked against the hand-computed tip position.
#include <stamp/scene/Kinematics.h>
#include <stamp/scene/RobotModel.h>

#include <cmath>
#include <iostream>

int main()
{
    const char *urdf = R"(<robot name="two_link">
  <link name="base"/><link name="upper"/><link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="tip"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
</robot>)";
    auto model = stamp::scene::RobotModel::loadString(urdf, "two_link.urdf");
    stamp::scene::Kinematics kinematics(model);
    Eigen::VectorXd q(2);
    q << M_PI / 2, 0.0;
    kinematics.update(q);
    const Eigen::Vector3d tip = kinematics.linkPose(model->linkIndex("tip")).translation();
    std::cout << "tip at " << tip.transpose() << " (expected 0 1 0)" << std::endl;
    return (tip - Eigen::Vector3d(0, 1, 0)).norm() < 1e-9 ? 0 : 1;
}
