// SPDX-License-Identifier: BSD-3-Clause
// Eq. 4 of the paper (Sec. IV-B) with NLopt: see KeyframeSolver.h for the formulation.
#include <stamp/keyframes/KeyframeSolver.h>

#include <nlopt.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace stamp::keyframes
{
    using scene::BodyId;
    using scene::CollisionWorld;
    using scene::DistanceResult;
    using scene::GroupId;
    using scene::Kinematics;
    using scene::RobotModel;

    namespace
    {
        constexpr double kPi = 3.14159265358979323846;
        /** m: a grasp face counts as closely approached when a workspace sample has the tool
            within this height of it with about its approach tilt (mobile robots). Faces that pass
            only the loose 0.15 m test are mostly out of reach: a wall brick's or tower part's
            side faces on the supply, whose nearest horizontal-tool sample is 0.10 / 0.14 m higher,
            ended every restart 7-16 cm off (wall / tower, one robot: 0 of ~480 restarts verified,
            ~80 % of all pick restarts); faces that verify had a sample within 0.011 m. */
        constexpr double kCloseApproachHeight = 0.05;
        /** Every this-many-th restart still draws its face among all plausible ones: the sampled
            workspace does not see collisions, and a loosely approached face may be the only one
            free. */
        constexpr int kLooseFaceRestartPeriod = 4;
        /** Restarts of a solve in which some mobile robot approaches none of its faces closely
            (at its pick and place): such solves are nearly hopeless, and the planner asks for
            them again at every search node (handover_tower, seed 1: 0 of 120 verified within 30
            restarts, 67 s of the run; tower m = 1, wall m = 1 / 5 / 10: none occur). A few restarts still give the
            collision-blind workspace test a chance to be wrong. */
        constexpr int kLooseOnlyRestarts = 3;

        /** Whether a workspace sample approaches a tool pose: not at all, loosely, closely. */
        enum class Approach
        {
            None,
            Loose,
            Close
        };

        // Where the part is at a keyframe, and so which pose the tool is constrained against.
        enum class PartAt
        {
            Start,
            Goal,
            Handover
        };

        bool isContact(TaskKind k)
        {
            return k != TaskKind::Retract;
        }

        /** Per robot model: reach bounds (Sec. IV-B's cheap pre-check), base structure, posture weights. */
        struct ModelInfo
        {
            bool mobile{false};    // q[0], q[1] prismatic along the root's x / y, q[2] yaw about z
            double reachMax{0.0};  // horizontal tool distance from the (base) z axis, m
            double reachMin{0.0};
            double zMin{0.0}, zMax{0.0};    // tool height in the root frame
            double forwardAngle{0.0};       // mean direction of the tool around the root z axis (mobile)
            Eigen::VectorXd postureWeight;  // 0 for base / unbounded joints
            // Sampled tool positions and approach directions (root frame, base joints at 0): the
            // cheap pre-check of a grasp face's approach direction at a given place.
            std::vector<Eigen::Vector3d> samplePos, sampleDir;
            /** The tool's approach axis never tilts (a crane hook): the two tilt rows of the
                orientation residual have zero gradient, which makes SLSQP's equality Jacobian
                rank-deficient (measured: it then ran to the cost minimum, ignoring the
                constraints). Such robots get only the twist row; the tilt is checked in verify(). */
            bool fixedAxis{false};
        };

        ModelInfo analyse(const RobotModel &model, const scene::EndEffector &ee)
        {
            ModelInfo info;
            const int n = model.dof();
            auto jointOf = [&](int k) -> const scene::Joint & {
                return model.joint(model.activeJoints()[static_cast<std::size_t>(k)]);
            };
            if (n >= 3)
            {
                const auto &jx = jointOf(0), &jy = jointOf(1), &jyaw = jointOf(2);
                info.mobile = jx.type == scene::JointType::Prismatic && jy.type == scene::JointType::Prismatic &&
                              jyaw.type != scene::JointType::Prismatic && jx.axis.isApprox(Eigen::Vector3d::UnitX()) &&
                              jy.axis.isApprox(Eigen::Vector3d::UnitY()) &&
                              jyaw.axis.isApprox(Eigen::Vector3d::UnitZ());
            }
            info.postureWeight = Eigen::VectorXd::Ones(n);
            for (int k = 0; k < n; ++k)
            {
                const auto &j = jointOf(k);
                const double range = model.upperLimits()[k] - model.lowerLimits()[k];
                if ((info.mobile && k < 3) || j.type == scene::JointType::Prismatic || !(range < 2 * kPi * 0.99))
                    info.postureWeight[k] = 0.0;  // where a base or slewing joint stands is no "posture"
            }
            // Reach bounds by deterministic sampling (fixed seed: a property of the model, not of a
            // solve, so it does not consume the caller's RNG).
            Kinematics kin(std::shared_ptr<const RobotModel>(std::shared_ptr<const RobotModel>{}, &model));
            std::mt19937_64 rng(12345);
            Eigen::VectorXd q(n);
            info.reachMax = 0.0;
            info.reachMin = std::numeric_limits<double>::infinity();
            info.zMin = std::numeric_limits<double>::infinity();
            info.zMax = -std::numeric_limits<double>::infinity();
            Eigen::Vector2d meanDir = Eigen::Vector2d::Zero();
            for (int s = 0; s < 5000; ++s)
            {
                for (int k = 0; k < n; ++k)
                {
                    double lo = model.lowerLimits()[k], hi = model.upperLimits()[k];
                    if (!std::isfinite(lo) || !std::isfinite(hi))
                        lo = -kPi, hi = kPi;
                    q[k] = std::uniform_real_distribution<double>(lo, hi)(rng);
                    if (info.mobile && k < 3)
                        q[k] = 0.0;
                }
                kin.update(q);
                const Eigen::Isometry3d X_tool = kin.toolPose(ee);
                const Eigen::Vector3d p = X_tool.translation();
                info.samplePos.push_back(p);
                info.sampleDir.push_back(X_tool.linear().col(2));
                const double r = p.head<2>().norm();
                info.reachMax = std::max(info.reachMax, r);
                info.reachMin = std::min(info.reachMin, r);
                info.zMin = std::min(info.zMin, p.z());
                info.zMax = std::max(info.zMax, p.z());
                if (r > 1e-6)
                    meanDir += p.head<2>() / r;
            }
            info.fixedAxis = true;
            for (const Eigen::Vector3d &d : info.sampleDir)
                if (d.dot(info.sampleDir.front()) < std::cos(1e-3))
                    info.fixedAxis = false;
            info.forwardAngle = meanDir.norm() > 1e-3 ? std::atan2(meanDir.y(), meanDir.x()) : 0.0;
            // Samples give an inner approximation: widen so the check never rejects a feasible case.
            const double slack = 0.05 + 0.05 * info.reachMax;
            info.reachMax += slack;
            info.reachMin = std::max(0.0, info.reachMin - slack);
            info.zMin -= slack;
            info.zMax += slack;
            return info;
        }

        double angleBetween(const Eigen::Matrix3d &A, const Eigen::Matrix3d &B)
        {
            const double c = std::clamp(0.5 * ((A.transpose() * B).trace() - 1.0), -1.0, 1.0);
            return std::acos(c);
        }

        /** \a yaw shifted by multiples of 2 pi to within pi of \a ref (continuity of the base). */
        double unwrapNear(double yaw, double ref)
        {
            while (yaw - ref > kPi)
                yaw -= 2 * kPi;
            while (yaw - ref < -kPi)
                yaw += 2 * kPi;
            return yaw;
        }

        /** One keyframe of the subproblem. */
        struct Slot
        {
            std::size_t robot{0};
            std::size_t task{0};
            TaskKind kind{TaskKind::Pick};
            PartAt partAt{PartAt::Start};
            double time{0.0};
            bool fixed{false};
            int offset{-1};  // first variable of q in x (-1 when fixed)
        };

        /** A subproblem's structure: slots, grasp owners, validation. */
        struct Layout
        {
            std::vector<Slot> slots;
            std::vector<std::vector<int>> slotOf;  // [robot][task] -> slot index
            std::vector<int> graspTask;            // per robot: task that chooses the grasp, -1 none
            std::vector<const scene::EndEffector *> tools;
            bool hasHandover{false};
            double handoverTime{0.0};
            int giver{-1}, taker{-1};  // robots of the handover (-1 without one)
        };

        Layout buildLayout(const Subproblem &p, const SwitchTimes &times, const FixedKeyframes *fixed)
        {
            if (p.robots.empty())
                throw std::invalid_argument("keyframes: subproblem without robots");
            if (!p.world.world || p.world.robotGroups.size() != p.robots.size() || !p.world.partBody.valid())
                throw std::invalid_argument(
                    "keyframes: world view needs a world, one robot group per robot and the part body");
            if (times.size() != p.robots.size())
                throw std::invalid_argument("keyframes: switch times must have one row per robot");
            Layout layout;
            layout.slotOf.resize(p.robots.size());
            layout.graspTask.assign(p.robots.size(), -1);
            bool haveGive = false, haveTake = false;
            for (std::size_t r = 0; r < p.robots.size(); ++r)
            {
                const RobotSpec &rs = p.robots[r];
                if (!rs.robot || !p.world.robotGroups[r])
                    throw std::invalid_argument("keyframes: robot " + std::to_string(r) + " has no instance or group");
                const scene::EndEffector *ee = rs.robot->model().findEndEffector(rs.endEffector);
                if (!ee)
                    throw std::invalid_argument("keyframes: robot '" + rs.robot->name() + "' has no end effector '" +
                                                rs.endEffector + "'");
                layout.tools.push_back(ee);
                if (times[r].size() != rs.tasks.size())
                    throw std::invalid_argument("keyframes: robot '" + rs.robot->name() +
                                                "' needs one switch time per task");
                const std::size_t nFixed =
                    fixed && r < fixed->configurations.size() ? fixed->configurations[r].size() : 0;
                if (nFixed > rs.tasks.size())
                    throw std::invalid_argument("keyframes: more fixed keyframes than tasks");
                bool holding = false;
                PartAt last = PartAt::Start;
                bool hadContact = false;
                for (std::size_t j = 0; j < rs.tasks.size(); ++j)
                {
                    Slot s;
                    s.robot = r;
                    s.task = j;
                    s.kind = rs.tasks[j];
                    s.time = times[r][j];
                    s.fixed = j < nFixed;
                    if (j > 0 && !(s.time >= times[r][j - 1]))
                        throw std::invalid_argument("keyframes: switch times of a robot must not decrease");
                    switch (s.kind)
                    {
                        case TaskKind::Pick:
                        case TaskKind::HandoverTake:
                            if (holding || layout.graspTask[r] >= 0)
                                throw std::invalid_argument(
                                    "keyframes: a robot grasps the part at most once per subproblem");
                            layout.graspTask[r] = static_cast<int>(j);
                            holding = true;
                            s.partAt = s.kind == TaskKind::Pick ? PartAt::Start : PartAt::Handover;
                            break;
                        case TaskKind::Place:
                        case TaskKind::HandoverGive:
                            if (!holding)
                                throw std::invalid_argument(std::string("keyframes: ") + toString(s.kind) +
                                                            " without a preceding pick or take");
                            holding = false;
                            s.partAt = s.kind == TaskKind::Place ? PartAt::Goal : PartAt::Handover;
                            break;
                        case TaskKind::Retract:
                            if (!hadContact)
                                throw std::invalid_argument("keyframes: retract without a preceding contact task");
                            s.partAt = last;
                            break;
                    }
                    if (s.kind == TaskKind::HandoverGive || s.kind == TaskKind::HandoverTake)
                    {
                        if (layout.hasHandover && std::abs(layout.handoverTime - s.time) > 1e-9)
                            throw std::invalid_argument("keyframes: handover give and take need the same switch time");
                        layout.hasHandover = true;
                        layout.handoverTime = s.time;
                        (s.kind == TaskKind::HandoverGive ? haveGive : haveTake) = true;
                        int &who = s.kind == TaskKind::HandoverGive ? layout.giver : layout.taker;
                        if (who >= 0 && who != static_cast<int>(r))
                            throw std::invalid_argument(
                                "keyframes: one handover per subproblem (one giver, one taker)");
                        who = static_cast<int>(r);
                    }
                    if (isContact(s.kind))
                    {
                        last = s.partAt;
                        hadContact = true;
                    }
                    layout.slotOf[r].push_back(static_cast<int>(layout.slots.size()));
                    layout.slots.push_back(s);
                }
            }
            if (haveGive != haveTake)
                throw std::invalid_argument("keyframes: a handover needs both a give and a take");
            if (haveGive && layout.giver == layout.taker)
                throw std::invalid_argument("keyframes: a robot cannot hand the part over to itself");
            return layout;
        }
    }  // namespace

    struct KeyframeSolver::Impl
    {
        Options options;
        SolveStats stats;
        // Keyed by model and tool (the reach samples are the tool's; a model may carry several).
        // Each entry keeps its model alive, so a key's address cannot be reused by another model
        // while cached (a long-lived solver sees many scenes).
        struct CachedInfo
        {
            std::shared_ptr<const RobotModel> model;
            ModelInfo info;
        };
        std::map<std::pair<const RobotModel *, std::string>, CachedInfo> infos;
        std::map<const scene::RobotInstance *, Kinematics> kinematics;
        /** Per worker w > 0 of Subproblem::parallel (index w - 1): kinematics of its own. */
        std::vector<std::map<const scene::RobotInstance *, Kinematics>> workerKinematics;
        /** One call of solve(): its state and phases (defined below, after Problem). */
        struct Solve;

        const ModelInfo &info(const scene::RobotInstance &robot, const scene::EndEffector &ee)
        {
            const auto key = std::make_pair(&robot.model(), ee.name);
            auto it = infos.find(key);
            if (it == infos.end())
                it = infos.emplace(key, CachedInfo{robot.modelPtr(), analyse(robot.model(), ee)}).first;
            return it->second.info;
        }
        Kinematics &kin(const scene::RobotInstance &robot) { return kin(robot, kinematics); }
        Kinematics &kin(const scene::RobotInstance &robot, std::size_t worker)
        {
            if (worker == 0)
                return kin(robot);
            if (workerKinematics.size() < worker)
                workerKinematics.resize(worker);
            return kin(robot, workerKinematics[worker - 1]);
        }
        static Kinematics &kin(const scene::RobotInstance &robot,
                               std::map<const scene::RobotInstance *, Kinematics> &kinematics)
        {
            auto it = kinematics.find(&robot);
            // A new instance at a freed instance's address may carry another model: rebuild then.
            if (it != kinematics.end() && &it->second.model() != &robot.model())
            {
                kinematics.erase(it);
                it = kinematics.end();
            }
            if (it == kinematics.end())
                it = kinematics.emplace(&robot, robot.makeKinematics()).first;
            it->second.setBasePose(robot.basePose());
            return it->second;
        }

        /** How well the tool can touch \a p_world with approach direction \a d_world, in one scan
            of the workspace samples. Mobile robots: some sample at about the same elevation of the
            approach axis (within 0.3; the base supplies x, y and yaw) and within 0.15 m of the
            height (Loose) or kCloseApproachHeight (Close). Fixed robots: a sample near the point and
            direction counts as Close (their samples are too sparse in 3-D to tell closer ones
            apart). The loose tolerances only skip hopeless restarts (a face the tool cannot face). */
        Approach approach(const RobotSpec &rs, const scene::EndEffector &ee, const Eigen::Vector3d &p_world,
                          const Eigen::Vector3d &d_world, double looseness = 1.0)
        {
            const ModelInfo &mi = info(*rs.robot, ee);
            const Eigen::Vector3d p = rs.robot->basePose().inverse() * p_world;
            const Eigen::Vector3d d = rs.robot->basePose().linear().transpose() * d_world;
            Approach best = Approach::None;
            for (std::size_t i = 0; i < mi.samplePos.size(); ++i)
            {
                if (mi.mobile)
                {
                    if (!(std::abs(mi.sampleDir[i].z() - d.z()) < 0.3))
                        continue;
                    const double gap = std::abs(mi.samplePos[i].z() - p.z());
                    if (gap < kCloseApproachHeight)
                        return Approach::Close;
                    if (gap < 0.15)
                        best = Approach::Loose;
                }
                else if ((mi.samplePos[i] - p).norm() < 0.25 * looseness && mi.sampleDir[i].dot(d) > 0.6 / looseness)
                    return Approach::Close;
            }
            return best;
        }

        bool mayReach(const RobotSpec &rs, const scene::EndEffector &ee, const Eigen::Vector3d &p_world, double radius)
        {
            const ModelInfo &mi = info(*rs.robot, ee);
            const Eigen::Vector3d p = rs.robot->basePose().inverse() * p_world;
            if (p.z() < mi.zMin - radius || p.z() > mi.zMax + radius)
                return false;
            const RobotModel &m = rs.robot->model();
            if (mi.mobile)
            {
                // Horizontal distance from the base's reachable x/y box.
                const double dx = std::max({m.lowerLimits()[0] - p.x(), 0.0, p.x() - m.upperLimits()[0]});
                const double dy = std::max({m.lowerLimits()[1] - p.y(), 0.0, p.y() - m.upperLimits()[1]});
                return std::hypot(dx, dy) <= mi.reachMax + radius;
            }
            const double r = p.head<2>().norm();
            return r <= mi.reachMax + radius && r >= mi.reachMin - radius;
        }
    };

    namespace
    {
        /** Everything one solve attempt needs; evaluates Eq. 4's cost, equalities, inequalities. */
        struct Problem
        {
            const Subproblem *sub{nullptr};
            const Layout *layout{nullptr};
            const Options *opt{nullptr};
            const FixedKeyframes *fixed{nullptr};
            std::vector<Kinematics *> kin;
            std::vector<const ModelInfo *> info;
            std::vector<Eigen::VectorXd> home, qStart;
            std::vector<std::vector<BodyId>> toolBodies;  // per robot: bodies rigidly moving with the tool
            GroupId partGroup;

            // Grasp per robot: fixed pose, or a family with variables.
            std::vector<const GraspFamily *> family;
            std::vector<std::array<int, 3>> graspVar;  // index in x of s, w, theta or -1
            std::vector<Eigen::Isometry3d> fixedGrasp;
            int handoverOffset{-1};  // x, y, z, yaw of the part in the air
            Eigen::Isometry3d fixedHandover{Eigen::Isometry3d::Identity()};
            Eigen::Matrix3d handoverR0{Eigen::Matrix3d::Identity()};
            int n{0};
            int nEq{0}, nIneq{0};
            std::vector<int> eqSlots;    // slots with a pose constraint (non-fixed)
            std::vector<int> ineqSlots;  // slots with collision constraints (non-fixed)

            // Cache of the last evaluation.
            std::vector<double> lastX;
            double f{0.0};
            Eigen::VectorXd gradF, h, g;
            Eigen::MatrixXd Jh, Jg;  // rows = constraints, cols = n
            long evaluations{0};
            Eigen::MatrixXd J6;  // scratch 6 x dof (resized per robot)

            /** Where one worker evaluates the collision rows of its keyframes: a view of the world
                (rowWorkers[0]: the subproblem's own, w > 0: sub->parallel.views[w - 1]), kinematics
                of its own per robot, its scratch. */
            struct RowWorker
            {
                const WorldView *view{nullptr};
                std::vector<Kinematics *> kin;
                std::vector<DistanceResult> pairs;
                Eigen::MatrixXd J6;
                Eigen::VectorXd gradient;
            };
            std::vector<RowWorker> rowWorkers;
            std::vector<int> slotRows;  // per ineqSlots entry: its first row of g

            Eigen::VectorXd q(const double *x, std::size_t r, std::size_t j) const
            {
                const Slot &s = layout->slots[static_cast<std::size_t>(layout->slotOf[r][j])];
                const int dof = kin[r]->model().dof();
                if (s.fixed)
                    return fixed->configurations[r][j];
                return Eigen::Map<const Eigen::VectorXd>(x + s.offset, dof);
            }

            Eigen::Isometry3d graspPose(const double *x, std::size_t r) const
            {
                if (!family[r])
                    return fixedGrasp[r];
                const auto &v = graspVar[r];
                const double s = v[0] >= 0 ? x[v[0]] : 0.0;
                const double w = v[1] >= 0 ? x[v[1]] : 0.0;
                const double th = v[2] >= 0 ? x[v[2]] : family[r]->theta0;
                return family[r]->pose(s, w, th);
            }

            Eigen::Isometry3d handoverPose(const double *x) const
            {
                if (handoverOffset < 0)
                    return fixedHandover;
                Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
                X.translation() = Eigen::Vector3d(x[handoverOffset], x[handoverOffset + 1], x[handoverOffset + 2]);
                X.linear() = Eigen::AngleAxisd(x[handoverOffset + 3], Eigen::Vector3d::UnitZ()) * handoverR0;
                return X;
            }

            Eigen::Isometry3d partPose(const double *x, PartAt at) const
            {
                switch (at)
                {
                    case PartAt::Start:
                        return sub->part.X_world_part_start;
                    case PartAt::Goal:
                        return sub->part.X_world_part_goal;
                    case PartAt::Handover:
                        return handoverPose(x);
                }
                return sub->part.X_world_part_start;
            }

            /** g_sw's tool target at slot s: X_world_part * X_part_tool * (retract offset). */
            Eigen::Isometry3d target(const double *x, const Slot &s) const
            {
                Eigen::Isometry3d X = partPose(x, s.partAt) * graspPose(x, s.robot);
                if (s.kind == TaskKind::Retract)
                    X = X * Eigen::Translation3d(0, 0, -opt->retractClearance);
                return X;
            }

            /** Put the world into the state of slot s (time, robots of the subproblem, part, allowed
                contacts). Returns which tool bodies were allowed to touch the part (to undo). */
            void stage(const double *x, const Slot &s, bool enable) const { stage(sub->world, kin, x, s, enable); }

            /** stage() in the world of \a view, posing the robots with \a kins. */
            void stage(const WorldView &view, const std::vector<Kinematics *> &kins, const double *x, const Slot &s,
                       bool enable) const
            {
                CollisionWorld &world = *view.world;
                if (enable && view.prepareAt)
                    view.prepareAt(s.time);
                for (std::size_t r = 0; r < sub->robots.size(); ++r)
                {
                    const auto *group = view.robotGroups[r];
                    // A robot takes part in this keyframe if it has a switch at the same time.
                    int slotHere = -1;
                    if (r == s.robot)
                        slotHere = layout->slotOf[r][s.task];
                    else
                        for (int si : layout->slotOf[r])
                            if (std::abs(layout->slots[static_cast<std::size_t>(si)].time - s.time) < 1e-9)
                                slotHere = si;
                    const bool present = slotHere >= 0;
                    if (!enable)
                    {
                        world.setGroupEnabled(group->group(), true);
                        for (BodyId b : toolBodies[r])
                            world.setAllowedContact(b, partGroup, false);
                        continue;
                    }
                    world.setGroupEnabled(group->group(), present);
                    if (!present)
                        continue;
                    const Slot &here = layout->slots[static_cast<std::size_t>(slotHere)];
                    group->update(world, *kins[r], q(x, r, here.task));
                    for (BodyId b : toolBodies[r])
                        world.setAllowedContact(b, partGroup, isContact(here.kind));
                }
                if (enable)
                    world.setBodyPose(view.partBody, partPose(x, s.partAt));
            }

            void evaluate(const double *x)
            {
                if (!lastX.empty() && std::equal(lastX.begin(), lastX.end(), x))
                    return;
                lastX.assign(x, x + n);
                ++evaluations;
                f = 0.0;
                gradF.setZero(n);
                h.setZero(nEq);
                Jh.setZero(nEq, n);
                g.setZero(nIneq);
                Jg.setZero(nIneq, n);
                addCost(x);
                addPoseEqualities(x);
                addCollisionRows(x);
            }

            /** Cost c_d (Eq. 4a): short motions between consecutive switches + posture. */
            void addCost(const double *x)
            {
                for (std::size_t r = 0; r < sub->robots.size(); ++r)
                {
                    for (std::size_t j = 0; j < layout->slotOf[r].size(); ++j)
                    {
                        const Slot &s = layout->slots[static_cast<std::size_t>(layout->slotOf[r][j])];
                        if (s.fixed)
                            continue;
                        const int dof = kin[r]->model().dof();
                        const Eigen::VectorXd qj = q(x, r, j);
                        const Eigen::VectorXd prev = j == 0 ? qStart[r] : q(x, r, j - 1);
                        const Eigen::VectorXd d = qj - prev;
                        const Eigen::VectorXd dp = qj - home[r];
                        f += opt->stepWeight * d.squaredNorm() +
                             opt->postureWeight * (info[r]->postureWeight.array() * dp.array().square()).sum();
                        for (int k = 0; k < dof; ++k)
                            gradF[s.offset + k] +=
                                2 * opt->stepWeight * d[k] + 2 * opt->postureWeight * info[r]->postureWeight[k] * dp[k];
                        if (j > 0)
                        {
                            const Slot &sp = layout->slots[static_cast<std::size_t>(layout->slotOf[r][j - 1])];
                            if (!sp.fixed)
                                for (int k = 0; k < dof; ++k)
                                    gradF[sp.offset + k] -= 2 * opt->stepWeight * d[k];
                        }
                    }
                }
            }

            /** g_sw / g_goal pose equalities (Eq. 4b, 4c): tool = X_world_part * X_part_tool (* retract
                offset), their rows h and Jacobian Jh. */
            void addPoseEqualities(const double *x)
            {
                int row = 0;
                for (int si : eqSlots)
                {
                    const Slot &s = layout->slots[static_cast<std::size_t>(si)];
                    const std::size_t r = s.robot;
                    const int dof = kin[r]->model().dof();
                    kin[r]->update(q(x, r, s.task));
                    const Eigen::Isometry3d X_tool = kin[r]->toolPose(*layout->tools[r]);
                    const Eigen::Isometry3d X_t = target(x, s);
                    const Eigen::Matrix3d R = X_tool.linear(), D = X_t.linear();
                    h.segment<3>(row) = X_tool.translation() - X_t.translation();
                    // Orientation residual: vector part of the error quaternion q_R q_D^-1 (sign chosen
                    // with w >= 0), i.e. sin(angle / 2) * axis. Unlike the vee of the skew part of
                    // R D^T it has no spurious zero at 180 deg and its Jacobian is regular up to
                    // 180 deg (the skew form is singular at 90 deg: SLSQP stalled there, measured).
                    Eigen::Quaterniond qe = Eigen::Quaterniond(R) * Eigen::Quaterniond(D).conjugate();
                    if (qe.w() < 0)
                        qe.coeffs() = -qe.coeffs();
                    const Eigen::Vector3d ev = qe.vec();
                    const bool twistOnly = info[r]->fixedAxis;
                    if (twistOnly)
                        h[row + 3] = ev.dot(D.col(2));
                    else
                        h.segment<3>(row + 3) = ev;
                    Eigen::Matrix3d vx;
                    vx << 0, -ev.z(), ev.y(), ev.z(), 0, -ev.x(), -ev.y(), ev.x(), 0;
                    // d v = 0.5 (w I - [v]x) omega_tool  -  0.5 (w I + [v]x) omega_target
                    const Eigen::Matrix3d Ar = 0.5 * (qe.w() * Eigen::Matrix3d::Identity() - vx);
                    const Eigen::Matrix3d At = -0.5 * (qe.w() * Eigen::Matrix3d::Identity() + vx);
                    J6.resize(6, dof);
                    kin[r]->toolJacobian(*layout->tools[r], J6);
                    if (!s.fixed)
                    {
                        Jh.block(row, s.offset, 3, dof) = J6.topRows<3>();
                        if (twistOnly)
                            Jh.block(row + 3, s.offset, 1, dof) = D.col(2).transpose() * Ar * J6.bottomRows<3>();
                        else
                            Jh.block(row + 3, s.offset, 3, dof) = Ar * J6.bottomRows<3>();
                    }
                    // Target twists of the parameters: the residual moves by -v and At * omega.
                    auto addParam = [&](int var, const Eigen::Vector3d &v, const Eigen::Vector3d &w) {
                        if (var < 0)
                            return;
                        Jh.block<3, 1>(row, var) -= v;
                        if (twistOnly)
                            Jh(row + 3, var) += D.col(2).dot(At * w);
                        else
                            Jh.block<3, 1>(row + 3, var) += At * w;
                    };
                    const Eigen::Isometry3d X_wp = partPose(x, s.partAt);
                    if (family[r])
                    {
                        addParam(graspVar[r][0], X_wp.linear() * family[r]->u, Eigen::Vector3d::Zero());
                        addParam(graspVar[r][1], X_wp.linear() * family[r]->v, Eigen::Vector3d::Zero());
                        // theta rotates about the tool z axis through the grasp point; a retract
                        // target lies on that axis, so its origin does not move.
                        addParam(graspVar[r][2], Eigen::Vector3d::Zero(), D.col(2));
                    }
                    if (s.partAt == PartAt::Handover && handoverOffset >= 0)
                    {
                        for (int k = 0; k < 3; ++k)
                            addParam(handoverOffset + k, Eigen::Vector3d::Unit(k), Eigen::Vector3d::Zero());
                        const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
                        addParam(handoverOffset + 3, z.cross(X_t.translation() - X_wp.translation()), z);
                    }
                    row += twistOnly ? 4 : 6;
                }
            }

            /** Collision rows g, Jg: signed distance >= margin at every remaining switch (Eq. 4b).
                The keyframes are independent of one another: with copies of the world
                (Subproblem::parallel) the workers share them out, each row where it would be
                with one worker, each keyframe answered alike in any copy. */
            void addCollisionRows(const double *x)
            {
                g.setConstant(-opt->collisionActivation);
                const std::size_t count = ineqSlots.size();
                slotRows.resize(count);
                int row = 0;
                for (std::size_t i = 0; i < count; ++i)
                {
                    slotRows[i] = row;
                    row += opt->collisionConstraintsPerKeyframe + (hasPartRow(slotAt(i)) ? 1 : 0);
                }
                const ParallelWorlds &parallel = sub->parallel;
                if (count < 2 || rowWorkers.size() < 2 || !parallel.run)
                {
                    for (std::size_t i = 0; i < count; ++i)
                        addSlotRows(rowWorkers.front(), x, i);
                    if (count > 0)
                        stage(x, slotAt(0), false);
                    return;
                }
                std::atomic<std::size_t> next{0};
                parallel.run([&](std::size_t w) {
                    if (w >= rowWorkers.size())
                        return;
                    RowWorker &worker = rowWorkers[w];
                    bool staged = false;
                    for (std::size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1))
                    {
                        addSlotRows(worker, x, i);
                        staged = true;
                    }
                    if (staged)
                        stage(*worker.view, worker.kin, x, slotAt(0), false);
                });
            }

            const Slot &slotAt(std::size_t i) const { return layout->slots[static_cast<std::size_t>(ineqSlots[i])]; }

            /** The part in the air at a give must clear the world too when its pose is a variable. */
            bool hasPartRow(const Slot &s) const
            {
                return s.partAt == PartAt::Handover && handoverOffset >= 0 && s.kind == TaskKind::HandoverGive;
            }

            /** The rows of the i-th slot of ineqSlots, evaluated in \a worker's world. */
            void addSlotRows(RowWorker &worker, const double *x, std::size_t i)
            {
                const int rowsPerSlot = opt->collisionConstraintsPerKeyframe;
                const Slot &s = slotAt(i);
                const int row = slotRows[i];
                const std::size_t r = s.robot;
                Kinematics &kinematics = *worker.kin[r];
                const int dof = kinematics.model().dof();
                stage(*worker.view, worker.kin, x, s, true);
                CollisionWorld &world = *worker.view->world;
                const auto *group = worker.view->robotGroups[r];
                std::vector<DistanceResult> &pairs = worker.pairs;
                // The closest pairs in a total order (ties by body ids): the constraint rows must
                // not depend on the order in which the broad phase happens to report pairs
                // (determinism).
                pairs = world.closestBelow(group->group(), opt->collisionMargin + opt->collisionActivation,
                                           static_cast<std::size_t>(rowsPerSlot));
                worker.J6.resize(6, dof);
                worker.gradient.resize(dof);
                // The distance gradients need robot r's kinematics at this slot's configuration.
                kinematics.update(q(x, r, s.task));
                for (int k = 0; k < rowsPerSlot && k < static_cast<int>(pairs.size()); ++k)
                {
                    g[row + k] = opt->collisionMargin - pairs[static_cast<std::size_t>(k)].distance;
                    group->distanceGradient(kinematics, pairs[static_cast<std::size_t>(k)], worker.gradient, worker.J6);
                    Jg.block(row + k, s.offset, 1, dof) = -worker.gradient.transpose();
                }
                if (!hasPartRow(s))
                    return;
                const int partRow = row + rowsPerSlot;
                const DistanceResult d =
                    world.minDistance(worker.view->partBody, opt->collisionMargin + opt->collisionActivation);
                if (d.found())
                {
                    g[partRow] = opt->collisionMargin - d.distance;
                    const Eigen::Vector3d p_h(x[handoverOffset], x[handoverOffset + 1], x[handoverOffset + 2]);
                    for (int k = 0; k < 3; ++k)
                        Jg(partRow, handoverOffset + k) = -d.normal[k];
                    Jg(partRow, handoverOffset + 3) = -d.normal.dot(Eigen::Vector3d::UnitZ().cross(d.pointA - p_h));
                }
            }

            static double objective(unsigned n, const double *x, double *grad, void *data)
            {
                auto *p = static_cast<Problem *>(data);
                p->evaluate(x);
                if (grad)
                    std::copy(p->gradF.data(), p->gradF.data() + n, grad);
                return p->f;
            }
            /** Phase 1: squared constraint violation (+ a trace of the cost), for LBFGS. */
            static double penalty(unsigned n, const double *x, double *grad, void *data)
            {
                auto *p = static_cast<Problem *>(data);
                p->evaluate(x);
                const Eigen::VectorXd gp = p->g.cwiseMax(0.0);
                const double w = 1e-3;
                if (grad)
                {
                    Eigen::Map<Eigen::VectorXd> G(grad, n);
                    G = 2.0 * p->Jh.transpose() * p->h + 2.0 * p->Jg.transpose() * gp + w * p->gradF;
                }
                return p->h.squaredNorm() + gp.squaredNorm() + w * p->f;
            }
            static void equalities(unsigned m, double *result, unsigned n, const double *x, double *grad, void *data)
            {
                auto *p = static_cast<Problem *>(data);
                p->evaluate(x);
                for (unsigned i = 0; i < m; ++i)
                {
                    result[i] = p->h[i];
                    if (grad)
                        for (unsigned k = 0; k < n; ++k)
                            grad[i * n + k] = p->Jh(i, k);
                }
            }
            static void inequalities(unsigned m, double *result, unsigned n, const double *x, double *grad, void *data)
            {
                auto *p = static_cast<Problem *>(data);
                p->evaluate(x);
                for (unsigned i = 0; i < m; ++i)
                {
                    result[i] = p->g[i];
                    if (grad)
                        for (unsigned k = 0; k < n; ++k)
                            grad[i * n + k] = p->Jg(i, k);
                }
            }
        };

        std::vector<BodyId> rigidToolBodies(const scene::RobotCollisionGroup &group, const RobotModel &model,
                                            int toolLink)
        {
            // The tool's rigid body: up from the tool link through fixed joints, then all links
            // hanging off that root through fixed joints (suction cup, fingers, hand).
            int root = toolLink;
            while (true)
            {
                const scene::Link &l = model.link(root);
                if (l.parentJoint < 0 || model.joint(l.parentJoint).isActive())
                    break;
                root = l.parentLink;
            }
            std::vector<BodyId> bodies;
            std::vector<int> stack{root};
            while (!stack.empty())
            {
                const int li = stack.back();
                stack.pop_back();
                if (group.linkBody(li).valid())
                    bodies.push_back(group.linkBody(li));
                for (int ji : model.link(li).childJoints)
                    if (!model.joint(ji).isActive())
                        stack.push_back(model.joint(ji).childLink);
            }
            return bodies;
        }

        /** Phase 3: damped Gauss-Newton on the violated constraints of Eq. 4b/4c (the pose
            equalities h and the collision rows g > 0), minimum-norm steps
            dx = -J^T (J J^T + lambda I)^-1 r clamped to the bounds, the cost ignored. NLopt's SLSQP
            often stops by xtol a few millimetres short of the manifold (measured on the 10-DoF iiwa:
            most restarts ended with |h| of 1 .. 70 mm after 20 .. 40 evaluations); the verification
            needs 1 mm / 0.5 deg, so a few Newton steps turn such a restart into a solution
            instead of a failure. Evaluations count against the solve's budget. */
        void polish(Problem &problem, std::vector<double> &x, const std::vector<double> &lb,
                    const std::vector<double> &ub, const Options &options, long budget)
        {
            auto violation = [&] { return problem.h.squaredNorm() + problem.g.cwiseMax(0.0).squaredNorm(); };
            problem.evaluate(x.data());
            double lambda = 1e-6;
            std::vector<double> trial(x.size());
            for (int it = 0; it < options.polishIterations && problem.evaluations < budget; ++it)
            {
                const double v0 = violation();
                if (problem.h.cwiseAbs().maxCoeff() < 1e-6 && (problem.g.size() == 0 || problem.g.maxCoeff() < 1e-6))
                    return;
                // Rows: all equalities, and the collision rows within 1 mm of active.
                std::vector<int> rows;
                for (int i = 0; i < problem.nIneq; ++i)
                    if (problem.g[i] > -1e-3)
                        rows.push_back(i);
                const int m = problem.nEq + static_cast<int>(rows.size());
                Eigen::MatrixXd J(m, problem.n);
                Eigen::VectorXd r(m);
                J.topRows(problem.nEq) = problem.Jh;
                r.head(problem.nEq) = problem.h;
                for (std::size_t k = 0; k < rows.size(); ++k)
                {
                    // Push inactive-but-near rows to a small positive clearance too.
                    J.row(problem.nEq + static_cast<int>(k)) = problem.Jg.row(rows[k]);
                    r[problem.nEq + static_cast<int>(k)] = problem.g[rows[k]] + 1e-3;
                }
                const Eigen::MatrixXd JJt = J * J.transpose();
                bool accepted = false;
                while (!accepted && lambda < 1e2 && problem.evaluations < budget)
                {
                    const Eigen::VectorXd y = (JJt + lambda * Eigen::MatrixXd::Identity(m, m)).ldlt().solve(r);
                    const Eigen::VectorXd dx = -J.transpose() * y;
                    for (std::size_t k = 0; k < x.size(); ++k)
                        trial[k] = std::clamp(x[k] + dx[static_cast<Eigen::Index>(k)], lb[k], ub[k]);
                    problem.evaluate(trial.data());
                    if (violation() < v0)
                    {
                        x = trial;
                        lambda = std::max(1e-9, lambda * 0.1);
                        accepted = true;
                    }
                    else
                        lambda *= 10.0;
                }
                if (!accepted)
                {
                    problem.evaluate(x.data());
                    return;
                }
            }
        }
    }  // namespace

    KeyframeSolver::KeyframeSolver(Options options) : impl_(std::make_unique<Impl>())
    {
        impl_->options = options;
    }
    KeyframeSolver::~KeyframeSolver() = default;
    KeyframeSolver::KeyframeSolver(KeyframeSolver &&) noexcept = default;
    KeyframeSolver &KeyframeSolver::operator=(KeyframeSolver &&) noexcept = default;
    const Options &KeyframeSolver::options() const
    {
        return impl_->options;
    }
    void KeyframeSolver::setOptions(const Options &options)
    {
        impl_->options = options;
    }
    const SolveStats &KeyframeSolver::lastStats() const
    {
        return impl_->stats;
    }

    namespace
    {
        /** Robots a and b (indices of the subproblem, -1: none) both hold with vacuum tools: at a
            handover they may share a face, side by side (the collision constraints and checks
            keep the tools apart). */
        bool vacuumPair(const Layout &layout, int a, int b)
        {
            return a >= 0 && b >= 0 &&
                   layout.tools[static_cast<std::size_t>(a)]->type == scene::EndEffectorType::Vacuum &&
                   layout.tools[static_cast<std::size_t>(b)]->type == scene::EndEffectorType::Vacuum;
        }

        /** The part's orientation in the air at a handover with yaw 0 (the handover pose's yaw
            turns it about the vertical). The part as it lay at its start, unless the taker's tool
            cannot tilt (a crane hook, ModelInfo::fixedAxis) with its approach axis vertical: then
            the taker's chosen face is turned to face the hook, by the least rotation from the
            start. Keeping the start orientation would leave the hook only the face that was on top
            at the pick, which the giver, picking from above, usually holds itself (a shared face
            is a handover grasp only for two vacuum tools, see vacuumPair): the paper's
            arm-to-crane handover has the arm present the part turned (Sec. V-D). */
        Eigen::Matrix3d handoverOrientation(const Subproblem &sub, const Layout &layout, const Problem &problem)
        {
            const Eigen::Matrix3d R_start = sub.part.X_world_part_start.linear();
            if (layout.taker < 0)
                return R_start;
            const auto t = static_cast<std::size_t>(layout.taker);
            const ModelInfo &info = *problem.info[t];
            if (!problem.family[t] || !info.fixedAxis || info.sampleDir.empty())
                return R_start;
            // The face normal the taker needs, in the world: against its approach direction.
            const Eigen::Vector3d needed = -(sub.robots[t].robot->basePose().linear() * info.sampleDir.front());
            if (std::abs(needed.z()) < 0.999)
                return R_start;  // a fixed but tilted approach: yaw would turn the face away again
            const Eigen::Vector3d faceNormal = R_start * -(problem.family[t]->R0.col(2));  // tool z = -normal
            return Eigen::Quaterniond::FromTwoVectors(faceNormal, needed.normalized()).toRotationMatrix() * R_start;
        }

        /** Why a phase of the solve ends it before (or without) a verified result; none: go on. */
        using Failure = std::optional<std::string>;
    }  // namespace

    /** One call of solve(): the subproblem's layout, Eq. 4's problem and the grasp faces each
        robot may draw, with the phases of the solve as member functions. Once: set up the robots
        and their faces, the handover, the variables, the pre-checks. Per restart: the discrete
        choices, the bounds and the random start, NLopt, the decoded keyframes (solve() then has
        them verified). */
    struct KeyframeSolver::Impl::Solve
    {
        using Clock = std::chrono::steady_clock;

        const Clock::time_point started;
        Impl &impl;
        const Options &options;
        const Subproblem &sub;
        const FixedKeyframes &fixed;
        const SwitchTimes &times;
        std::mt19937_64 &rng;
        const Keyframes *warmStart;
        Layout layout;
        std::size_t robotCount{0};
        Problem problem;
        /** Per robot: the grasp families (faces) its restarts draw from (empty: the grasp is fixed or
            the robot grasps nothing). */
        std::vector<std::vector<GraspFamily>> families;
        /** Per family: a workspace sample approaches it closely at every place the tool touches the
            part (mobile robots; always for fixed ones, whose samples are too sparse to tell). */
        std::vector<std::vector<char>> closeFamily;
        bool handoverVariable{false};
        int configurationVariables{0};  // the configurations come first in x
        int variableCount{0};           // all variables of the current restart
        std::vector<double> x, lb, ub;
        std::string budgetNote;
        int restartLimit{0};

        Solve(Impl &solverImpl, const Subproblem &subproblem, const FixedKeyframes &fixedKeyframes,
              const SwitchTimes &switchTimes, std::mt19937_64 &random, const Keyframes *warm)
          : started(Clock::now())
          , impl(solverImpl)
          , options(solverImpl.options)
          , sub(subproblem)
          , fixed(fixedKeyframes)
          , times(switchTimes)
          , rng(random)
          , warmStart(warm)
        {
            impl.stats = SolveStats{};
            layout = buildLayout(sub, times, &fixed);
            robotCount = sub.robots.size();
        }
        Solve(const Solve &) = delete;
        Solve &operator=(const Solve &) = delete;

        double seconds() const { return std::chrono::duration<double>(Clock::now() - started).count(); }
        CollisionWorld &collisionWorld() const { return *sub.world.world; }

        std::optional<Keyframes> fail(const std::string &why)
        {
            impl.stats.failure = why;
            impl.stats.seconds = seconds();
            return std::nullopt;
        }

        // ---- once per solve ----

        /** Everything before the first restart; a failure means no restart can succeed. */
        Failure prepare()
        {
            setUpProblem();
            for (std::size_t r = 0; r < robotCount; ++r)
                if (Failure why = setUpRobot(r))
                    return why;
            setUpHandover();
            if (Failure why = layOutVariables())
                return why;
            if (Failure why = checkReach())
                return why;
            if (Failure why = checkGoalFree())
                return why;
            setUpRowWorkers();
            limitRestarts();
            return std::nullopt;
        }

        /** The workers of Problem::addCollisionRows: the subproblem's world, and each copy of
            Subproblem::parallel (synced now) with kinematics of its own. */
        void setUpRowWorkers()
        {
            problem.rowWorkers.assign(1, Problem::RowWorker{});
            problem.rowWorkers[0].view = &sub.world;
            problem.rowWorkers[0].kin = problem.kin;
            const ParallelWorlds &parallel = sub.parallel;
            if (parallel.views.empty() || !parallel.run || problem.ineqSlots.size() < 2)
                return;
            for (std::size_t w = 1; w <= parallel.views.size(); ++w)
            {
                const WorldView &view = parallel.views[w - 1];
                if (view.world == nullptr || view.world == sub.world.world || view.partBody != sub.world.partBody ||
                    view.robotGroups.size() != robotCount)
                    throw std::invalid_argument("keyframes: parallel view " + std::to_string(w - 1) +
                                                " is not a copy of the subproblem's world");
                Problem::RowWorker worker;
                worker.view = &view;
                for (std::size_t r = 0; r < robotCount; ++r)
                {
                    if (view.robotGroups[r] == nullptr ||
                        view.robotGroups[r]->group() != sub.world.robotGroups[r]->group())
                        throw std::invalid_argument("keyframes: parallel view " + std::to_string(w - 1) +
                                                    " has another group for robot " + std::to_string(r));
                    worker.kin.push_back(&impl.kin(*sub.robots[r].robot, w));
                }
                problem.rowWorkers.push_back(std::move(worker));
            }
            if (parallel.sync)
                parallel.sync();
        }

        void setUpProblem()
        {
            problem.sub = &sub;
            problem.layout = &layout;
            problem.opt = &options;
            problem.fixed = &fixed;
            problem.partGroup = collisionWorld().bodyGroup(sub.world.partBody);
            problem.family.assign(robotCount, nullptr);
            problem.graspVar.assign(robotCount, {-1, -1, -1});
            problem.fixedGrasp.assign(robotCount, Eigen::Isometry3d::Identity());
            families.resize(robotCount);
            closeFamily.resize(robotCount);
        }

        /** Robot r's kinematics, posture terms and tool bodies, and its grasp: the fixed one, or
            the faces its restarts may draw. */
        Failure setUpRobot(std::size_t r)
        {
            const RobotSpec &rs = sub.robots[r];
            problem.kin.push_back(&impl.kin(*rs.robot));
            problem.info.push_back(&impl.info(*rs.robot, *layout.tools[r]));
            problem.home.push_back(rs.robot->model().home());
            problem.qStart.push_back(rs.q_start.size() == rs.robot->dof() ? rs.q_start : rs.robot->model().home());
            problem.toolBodies.push_back(
                rigidToolBodies(*sub.world.robotGroups[r], rs.robot->model(), layout.tools[r]->link));
            const int gt = layout.graspTask[r];
            const bool graspFixed =
                gt >= 0 && layout.slots[static_cast<std::size_t>(layout.slotOf[r][static_cast<std::size_t>(gt)])].fixed;
            if (graspFixed)
            {
                if (r >= fixed.grasps.size() || !fixed.grasps[r])
                    throw std::invalid_argument("keyframes: a fixed pick/take needs its grasp in the fixed keyframes");
                problem.fixedGrasp[r] = fixed.grasps[r]->X_part_tool;
                return std::nullopt;
            }
            if (gt < 0)
                return std::nullopt;
            const std::vector<GraspFamily> candidates = graspCandidates(r);
            keepApproachableFaces(r, candidates);
            if (candidates.empty())
                return "robot '" + rs.robot->name() + "': no grasp of the part fits its tool";
            // No face approachable anywhere it must touch the part: infeasible without a
            // single restart (an out-of-reach part must be rejected quickly). The sampled
            // workspace is an inner approximation. Mobile robots: only height and tilt are
            // tested, the 5000 samples cover that 2-D band densely, so the verdict stands.
            // Fixed robots: the samples are sparse in 3-D (the crane: one per ~0.03 m^3,
            // measured false rejections), so the verdict needs a re-check with 4x the radius
            // and a 4x wider cone; if that finds a sample, all faces stay candidates.
            if (families[r].empty())
            {
                if (!anyFaceApproachedLoosely(r, candidates))
                {
                    impl.stats.skippedUnreachable = options.maxRestarts;
                    return "robot '" + rs.robot->name() +
                           "' cannot approach any face of the part where it must touch it (workspace samples)";
                }
                families[r] = candidates;
                closeFamily[r].assign(candidates.size(), 1);
            }
            return std::nullopt;
        }

        /** Robot r's tool's grasp families without the faces the part rests on at its pick
            (start) or its place (goal): those cannot be touched (restsOnFace: facing down onto a
            support, in the world at the switch time; robots are no supports). */
        std::vector<GraspFamily> graspCandidates(std::size_t r) const
        {
            std::vector<GraspFamily> candidates;
            for (const GraspFamily &gf :
                 graspFamilies(*layout.tools[r], sub.part.size, options.faceInset, options.fingerDepth))
            {
                const Eigen::Vector3d n = boxFaces(sub.part.size)[static_cast<std::size_t>(gf.face)].normal;
                bool ok = true;
                for (int si : layout.slotOf[r])
                {
                    const Slot &s = layout.slots[static_cast<std::size_t>(si)];
                    if (!ok || s.partAt == PartAt::Handover || !isContact(s.kind))
                        continue;
                    const Eigen::Isometry3d &X =
                        s.partAt == PartAt::Start ? sub.part.X_world_part_start : sub.part.X_world_part_goal;
                    if ((X.linear() * n).z() >= -0.7)
                        continue;  // not facing down: nothing to test (and no world update)
                    if (sub.world.prepareAt)
                        sub.world.prepareAt(s.time);
                    ok = !restsOnFace(collisionWorld(), sub.world.partBody, sub.part.size, X, n);
                }
                if (ok)
                    candidates.push_back(gf);
            }
            return candidates;
        }

        /** Of \a candidates, robot r keeps the faces its tool can approach where the part is
            (sampled workspace), each marked whether a sample approaches it closely everywhere
            (see closeFamily); the others count as skipped. */
        void keepApproachableFaces(std::size_t r, const std::vector<GraspFamily> &candidates)
        {
            const RobotSpec &rs = sub.robots[r];
            for (const GraspFamily &gf : candidates)
            {
                bool plausible = true;
                bool close = true;
                for (int si : layout.slotOf[r])
                {
                    const Slot &s = layout.slots[static_cast<std::size_t>(si)];
                    if (s.partAt == PartAt::Handover || s.kind == TaskKind::Retract)
                        continue;
                    const Eigen::Isometry3d X =
                        (s.partAt == PartAt::Start ? sub.part.X_world_part_start : sub.part.X_world_part_goal) *
                        gf.pose(0, 0, gf.theta0);
                    const Approach a = plausible
                                           ? impl.approach(rs, *layout.tools[r], X.translation(), X.linear().col(2))
                                           : Approach::None;
                    plausible = a != Approach::None;
                    close = close && a == Approach::Close;
                }
                if (plausible)
                {
                    families[r].push_back(gf);
                    closeFamily[r].push_back(close ? 1 : 0);
                }
                else
                    ++impl.stats.skippedUnreachable;
            }
        }

        /** The re-check of a fixed robot with 4x the radius and a 4x wider cone: does a sample
            approach some candidate face everywhere the tool touches the part? (Never for a
            mobile robot, whose verdict stands.) */
        bool anyFaceApproachedLoosely(std::size_t r, const std::vector<GraspFamily> &candidates)
        {
            const RobotSpec &rs = sub.robots[r];
            bool loosely = false;
            const ModelInfo &mi = impl.info(*rs.robot, *layout.tools[r]);
            for (const GraspFamily &gf : candidates)
            {
                bool plausible = !mi.mobile;
                for (int si : layout.slotOf[r])
                {
                    const Slot &s = layout.slots[static_cast<std::size_t>(si)];
                    if (!plausible || s.partAt == PartAt::Handover || s.kind == TaskKind::Retract)
                        continue;
                    const Eigen::Isometry3d X =
                        (s.partAt == PartAt::Start ? sub.part.X_world_part_start : sub.part.X_world_part_goal) *
                        gf.pose(0, 0, gf.theta0);
                    plausible =
                        impl.approach(rs, *layout.tools[r], X.translation(), X.linear().col(2), 4.0) != Approach::None;
                }
                loosely = loosely || plausible;
            }
            return loosely;
        }

        /** A handover pose fixed by an earlier switch, or free (variables) when every handover
            keyframe is free. */
        void setUpHandover()
        {
            if (!layout.hasHandover)
                return;
            bool anyFree = false, anyFixed = false;
            for (const Slot &s : layout.slots)
                if (s.partAt == PartAt::Handover && s.kind != TaskKind::Retract)
                    (s.fixed ? anyFixed : anyFree) = true;
            if (anyFixed)
            {
                if (!fixed.X_world_part_handover)
                    throw std::invalid_argument("keyframes: a fixed handover keyframe needs the handover pose");
                problem.fixedHandover = *fixed.X_world_part_handover;
            }
            handoverVariable = anyFree && !anyFixed;
        }

        /** Variable layout: the configurations of the free slots first (the grasp parameters and
            the handover pose follow per restart). */
        Failure layOutVariables()
        {
            std::vector<Slot> &slots = layout.slots;
            int n = 0;
            for (Slot &s : slots)
                if (!s.fixed)
                {
                    s.offset = n;
                    n += sub.robots[s.robot].robot->dof();
                    problem.eqSlots.push_back(static_cast<int>(&s - slots.data()));
                    problem.ineqSlots.push_back(static_cast<int>(&s - slots.data()));
                }
            configurationVariables = n;
            variableCount = n;
            if (problem.eqSlots.empty())
                return "nothing to solve: every keyframe is fixed";
            return std::nullopt;
        }

        /** Deterministic pre-check (skips all restarts when hopeless): the workspace bounds reach
            the part wherever a free slot touches it at its start or goal. */
        Failure checkReach()
        {
            const double radius = 0.5 * sub.part.size.norm();
            for (const Slot &s : layout.slots)
            {
                if (s.fixed || s.partAt == PartAt::Handover)
                    continue;
                const Eigen::Vector3d p =
                    (s.partAt == PartAt::Start ? sub.part.X_world_part_start : sub.part.X_world_part_goal)
                        .translation();
                if (!impl.mayReach(sub.robots[s.robot], *layout.tools[s.robot], p, radius + options.retractClearance))
                {
                    impl.stats.skippedUnreachable = options.maxRestarts;
                    return "robot '" + sub.robots[s.robot].robot->name() + "' cannot reach the part for its " +
                           toString(s.kind) + " (workspace bounds)";
                }
            }
            return std::nullopt;
        }

        /** Blocked goal: the part at its goal (all subproblem robots away) must not penetrate. */
        Failure checkGoalFree()
        {
            CollisionWorld &world = collisionWorld();
            for (const Slot &s : layout.slots)
            {
                if (s.fixed || s.kind != TaskKind::Place)
                    continue;
                if (sub.world.prepareAt)
                    sub.world.prepareAt(s.time);
                for (std::size_t r = 0; r < robotCount; ++r)
                    world.setGroupEnabled(sub.world.robotGroups[r]->group(), false);
                world.setBodyPose(sub.world.partBody, sub.part.X_world_part_goal);
                const DistanceResult d = world.minDistance(sub.world.partBody, 0.0);
                for (std::size_t r = 0; r < robotCount; ++r)
                    world.setGroupEnabled(sub.world.robotGroups[r]->group(), true);
                if (d.found() && d.distance < -options.goalPenetration)
                    return "goal pose is blocked (penetration " + std::to_string(-d.distance) + " m with '" +
                           world.bodyName(d.bodyB) + "')";
            }
            return std::nullopt;
        }

        /** kLooseOnlyRestarts when some mobile robot approaches none of its faces closely. */
        void limitRestarts()
        {
            restartLimit = options.maxRestarts;
            for (std::size_t r = 0; r < robotCount; ++r)
                if (!families[r].empty() &&
                    std::none_of(closeFamily[r].begin(), closeFamily[r].end(), [](char c) { return c != 0; }))
                {
                    restartLimit = std::min(restartLimit, kLooseOnlyRestarts);
                    budgetNote = "restarts cut to " + std::to_string(kLooseOnlyRestarts) + ": robot '" +
                                 sub.robots[r].robot->name() + "' approaches no face closely";
                }
        }

        // ---- per restart ----

        /** Count-based budgets only (deterministic); the wall clock only as an explicit opt-in. */
        bool budgetSpent()
        {
            if (problem.evaluations >= options.maxTotalEvaluations)
            {
                budgetNote = "evaluation budget spent";
                return true;
            }
            if (seconds() > options.timeLimit)
            {
                budgetNote = "time limit";
                return true;
            }
            return false;
        }

        /** Random discrete choices: a grasp family (face) per grasping robot, with its variables.
            At a handover both tools hold the part at once: the giver chooses first, the taker
            among the other faces (or any face, when both are vacuum tools, see below). False when
            the taker has no face left (every restart would make the same empty choice). */
        bool chooseGraspFaces(int restart)
        {
            variableCount = configurationVariables;
            std::vector<std::size_t> order(robotCount);
            for (std::size_t r = 0; r < robotCount; ++r)
                order[r] = r;
            if (layout.giver > 0)
                std::swap(order[0], order[static_cast<std::size_t>(layout.giver)]);
            for (const std::size_t r : order)
            {
                problem.family[r] = nullptr;
                problem.graspVar[r] = {-1, -1, -1};
            }
            for (const std::size_t r : order)
            {
                if (families[r].empty())
                    continue;
                std::vector<std::size_t> allowed = facesLeft(r);
                if (allowed.empty())
                    return false;
                // Restarts draw from the closely approached faces; every kLooseFaceRestartPeriod-th
                // restart (or when there are none) from all plausible ones.
                if (restart % kLooseFaceRestartPeriod != kLooseFaceRestartPeriod - 1)
                {
                    std::vector<std::size_t> close;
                    for (std::size_t k : allowed)
                        if (closeFamily[r][k])
                            close.push_back(k);
                    if (!close.empty())
                        allowed = std::move(close);
                }
                const std::size_t choice =
                    allowed[std::uniform_int_distribution<std::size_t>(0, allowed.size() - 1)(rng)];
                const GraspFamily &gf = families[r][choice];
                problem.family[r] = &gf;
                if (gf.rangeU > 0)
                    problem.graspVar[r][0] = variableCount++;
                if (gf.rangeV > 0)
                    problem.graspVar[r][1] = variableCount++;
                if (gf.freeRotation)
                    problem.graspVar[r][2] = variableCount++;
            }
            return true;
        }

        /** Robot r's families it may choose: at a handover, not its partner's face (unless both
            are vacuum tools), and as the giver none that would leave the taker without a face. */
        std::vector<std::size_t> facesLeft(std::size_t r) const
        {
            std::vector<std::size_t> allowed;
            const int partner = static_cast<int>(r) == layout.taker   ? layout.giver
                                : static_cast<int>(r) == layout.giver ? layout.taker
                                                                      : -1;
            // Two vacuum tools may share a face: the arm that picked a block from above can
            // hand it to a hook that must hold the same top face to place it.
            const bool shareable = vacuumPair(layout, static_cast<int>(r), partner);
            for (std::size_t k = 0; k < families[r].size(); ++k)
            {
                const int face = families[r][k].face;
                bool ok = true;
                if (partner >= 0 && !shareable)
                {
                    const auto g = static_cast<std::size_t>(partner);
                    if (problem.family[g])  // the partner chose already (the giver)
                        ok = problem.family[g]->face != face;
                    else if (!families[g].empty())  // the partner chooses next: leave it a face
                        ok = std::any_of(families[g].begin(), families[g].end(),
                                         [&](const GraspFamily &f) { return f.face != face; });
                    else if (g < fixed.grasps.size() && fixed.grasps[g])
                        ok = fixed.grasps[g]->face != face;
                }
                if (ok)
                    allowed.push_back(k);
            }
            return allowed;
        }

        /** The handover variables (after the grasp parameters) and the problem's dimensions. */
        void sizeProblem()
        {
            problem.handoverOffset = -1;
            if (handoverVariable)
            {
                problem.handoverOffset = variableCount;
                variableCount += 4;
                problem.handoverR0 = handoverOrientation(sub, layout, problem);
            }
            problem.n = variableCount;
            problem.nEq = 0;
            for (int si : problem.eqSlots)
                problem.nEq += problem.info[layout.slots[static_cast<std::size_t>(si)].robot]->fixedAxis ? 4 : 6;
            problem.nIneq = 0;
            for (int si : problem.ineqSlots)
                problem.nIneq +=
                    options.collisionConstraintsPerKeyframe +
                    ((handoverVariable && layout.slots[static_cast<std::size_t>(si)].kind == TaskKind::HandoverGive)
                         ? 1
                         : 0);
            problem.lastX.clear();
        }

        /** Bounds and random initialization (Sec. IV-B: random configurations). Returns the warm
            start when this restart starts from it. */
        const Keyframes *initialize(int restart)
        {
            x.assign(static_cast<std::size_t>(variableCount), 0.0);
            lb.assign(static_cast<std::size_t>(variableCount), -HUGE_VAL);
            ub.assign(static_cast<std::size_t>(variableCount), HUGE_VAL);
            std::normal_distribution<double> noise(0.0, options.initNoise);
            std::uniform_real_distribution<double> unitInterval(0.0, 1.0);
            // Grasp parameters and the handover pose first, then the configurations (a mobile base
            // of a handover keyframe starts around handoverInit); this order of the RNG draws is
            // part of the same-seed, same-keyframes guarantee.
            initializeGrasps(unitInterval);
            const Eigen::Vector3d handoverInit = initializeHandover(unitInterval);
            // The first restart from the warm start, if nothing discrete is left to choose (the
            // warm start's grasp and handover pose are then the ones fixed here too).
            const bool noChoice = !handoverVariable && std::all_of(families.begin(), families.end(),
                                                                   [](const auto &f) { return f.empty(); });
            const Keyframes *warm = restart == 0 && noChoice ? warmStart : nullptr;
            for (std::size_t r = 0; r < robotCount; ++r)
                initializeConfigurations(r, warm, handoverInit, noise, unitInterval);
            return warm;
        }

        void initializeGrasps(std::uniform_real_distribution<double> &unitInterval)
        {
            for (std::size_t r = 0; r < robotCount; ++r)
            {
                if (!problem.family[r])
                    continue;
                const GraspFamily &gf = *problem.family[r];
                const auto &v = problem.graspVar[r];
                if (v[0] >= 0)
                {
                    lb[v[0]] = -gf.rangeU, ub[v[0]] = gf.rangeU;
                    x[v[0]] = gf.rangeU * (2 * unitInterval(rng) - 1) * 0.5;
                }
                if (v[1] >= 0)
                {
                    lb[v[1]] = -gf.rangeV, ub[v[1]] = gf.rangeV;
                    x[v[1]] = gf.rangeV * (2 * unitInterval(rng) - 1) * 0.5;
                }
                if (v[2] >= 0)
                {
                    lb[v[2]] = -2 * kPi, ub[v[2]] = 2 * kPi;
                    x[v[2]] = 2 * kPi * unitInterval(rng) - kPi;
                }
            }
        }

        /** Where the part is in the air at a handover to start with (drawn at every restart, used
            by the mobile bases' start), and the handover variables when free. */
        Eigen::Vector3d initializeHandover(std::uniform_real_distribution<double> &unitInterval)
        {
            Eigen::Vector3d handoverInit =
                0.5 * (sub.part.X_world_part_start.translation() + sub.part.X_world_part_goal.translation());
            handoverInit.z() = std::max(handoverInit.z(), 1.2) + 0.3 * unitInterval(rng);
            if (handoverVariable)
            {
                const int h0 = problem.handoverOffset;
                for (int k = 0; k < 3; ++k)
                {
                    x[h0 + k] = handoverInit[k];
                    lb[h0 + k] = handoverInit[k] - 10.0;
                    ub[h0 + k] = handoverInit[k] + 10.0;
                }
                lb[h0 + 2] = 0.0;
                x[h0 + 3] = 2 * kPi * unitInterval(rng) - kPi;
                lb[h0 + 3] = -2 * kPi;
                ub[h0 + 3] = 2 * kPi;
            }
            return handoverInit;
        }

        /** Robot r's free keyframes: joint bounds, and the warm start or a random start (a fixed
            robot: uniform in its limits or around home; a mobile one: the arm around home, the
            base around the part where the keyframe touches it, facing it). */
        void initializeConfigurations(std::size_t r, const Keyframes *warm, const Eigen::Vector3d &handoverInit,
                                      std::normal_distribution<double> &noise,
                                      std::uniform_real_distribution<double> &unitInterval)
        {
            const RobotModel &m = sub.robots[r].robot->model();
            const ModelInfo &mi = *problem.info[r];
            const int dof = m.dof();
            PartAt lastAt = PartAt::Start;
            double phi = 0.0, dist = 0.0, yawNoise = 0.0;
            bool haveBase = false;
            Eigen::VectorXd prev = problem.qStart[r];
            for (std::size_t j = 0; j < layout.slotOf[r].size(); ++j)
            {
                const Slot &s = layout.slots[static_cast<std::size_t>(layout.slotOf[r][j])];
                if (s.fixed)
                {
                    prev = fixed.configurations[r][j];
                    continue;
                }
                for (int k = 0; k < dof; ++k)
                {
                    lb[static_cast<std::size_t>(s.offset + k)] = m.lowerLimits()[k];
                    ub[static_cast<std::size_t>(s.offset + k)] = m.upperLimits()[k];
                }
                Eigen::VectorXd qi(dof);
                if (warm != nullptr && r < warm->configurations.size() && j < warm->configurations[r].size() &&
                    warm->configurations[r][j].size() == dof)
                    qi = warm->configurations[r][j];
                else
                {
                    const bool uniform = !mi.mobile && unitInterval(rng) < 0.5;
                    for (int k = 0; k < dof; ++k)
                    {
                        double lo = m.lowerLimits()[k], hi = m.upperLimits()[k];
                        if (!std::isfinite(lo) || !std::isfinite(hi))
                            lo = -kPi, hi = kPi;
                        qi[k] = uniform ? lo + (hi - lo) * unitInterval(rng) : problem.home[r][k] + noise(rng);
                    }
                    if (mi.mobile)
                    {
                        // Base around the part where this keyframe touches it, facing it;
                        // keyframes at the same place (place, then retract) start from the
                        // same base.
                        if (!haveBase || s.partAt != lastAt)
                        {
                            phi = 2 * kPi * unitInterval(rng);
                            dist =
                                mi.reachMax * (options.baseDistanceMin +
                                               (options.baseDistanceMax - options.baseDistanceMin) * unitInterval(rng));
                            yawNoise = 0.3 * (2 * unitInterval(rng) - 1);
                            haveBase = true;
                        }
                        const Eigen::Vector3d p_world =
                            s.partAt == PartAt::Start  ? sub.part.X_world_part_start.translation()
                            : s.partAt == PartAt::Goal ? sub.part.X_world_part_goal.translation()
                                                       : handoverInit;
                        const Eigen::Vector3d p = sub.robots[r].robot->basePose().inverse() * p_world;
                        qi[0] = p.x() - dist * std::cos(phi);
                        qi[1] = p.y() - dist * std::sin(phi);
                        qi[2] = unwrapNear(phi - mi.forwardAngle + yawNoise, prev[2]);
                    }
                }
                lastAt = s.partAt;
                qi = m.clampToLimits(qi);
                for (int k = 0; k < dof; ++k)
                    x[static_cast<std::size_t>(s.offset + k)] = qi[k];
                prev = qi;
            }
        }

        /** NLopt: the feasibility phase (unless from the warm start), SLSQP, the polish. */
        void optimize(const Keyframes *warm)
        {
            const long before = problem.evaluations;
            auto remaining = [&] { return std::max<long>(1, options.maxTotalEvaluations - problem.evaluations); };
            const auto n = static_cast<unsigned>(variableCount);
            // A warm start is near the constraint manifold already: straight to the constrained phase.
            if (options.feasibilityPhase && warm == nullptr)
            {
                // Phase 1: LBFGS on the squared violation brings the start near the constraint
                // manifold; SLSQP alone stalls from far-off random starts (line search collapse,
                // measured: most restarts ended by xtol after ~15 evaluations).
                nlopt_opt pre = nlopt_create(NLOPT_LD_LBFGS, n);
                nlopt_set_lower_bounds(pre, lb.data());
                nlopt_set_upper_bounds(pre, ub.data());
                nlopt_set_min_objective(pre, &Problem::penalty, &problem);
                nlopt_set_maxeval(pre, static_cast<int>(std::min<long>(options.feasibilityEvaluations, remaining())));
                nlopt_set_stopval(pre, 1e-10);
                nlopt_set_xtol_rel(pre, 1e-10);
                double fp = 0.0;
                nlopt_optimize(pre, x.data(), &fp);
                nlopt_destroy(pre);
            }
            nlopt_opt solver = nlopt_create(NLOPT_LD_SLSQP, n);
            nlopt_set_lower_bounds(solver, lb.data());
            nlopt_set_upper_bounds(solver, ub.data());
            nlopt_set_min_objective(solver, &Problem::objective, &problem);
            const std::vector<double> tolEq(static_cast<std::size_t>(problem.nEq), 1e-6);
            const std::vector<double> tolIneq(static_cast<std::size_t>(problem.nIneq), 1e-6);
            nlopt_add_equality_mconstraint(solver, static_cast<unsigned>(problem.nEq), &Problem::equalities, &problem,
                                           tolEq.data());
            if (problem.nIneq > 0)
                nlopt_add_inequality_mconstraint(solver, static_cast<unsigned>(problem.nIneq), &Problem::inequalities,
                                                 &problem, tolIneq.data());
            nlopt_set_maxeval(solver, static_cast<int>(std::min<long>(options.maxEvaluations, remaining())));
            nlopt_set_xtol_rel(solver, 1e-8);
            // No ftol: NLopt's SLSQP tests it on f alone and stops while still infeasible (measured:
            // most restarts ended after ~5 evaluations with 1e-10).
            nlopt_set_ftol_rel(solver, 0.0);
            double fval = 0.0;
            nlopt_optimize(solver, x.data(), &fval);  // the result is judged by the independent verification
            nlopt_destroy(solver);
            if (options.polishIterations > 0)
                polish(problem, x, lb, ub, options, options.maxTotalEvaluations);
            ++impl.stats.restarts;
            impl.stats.evaluations += problem.evaluations - before;
        }

        /** The keyframes of the restart's x (configurations, grasps, handover pose) and their cost. */
        Keyframes decode()
        {
            Keyframes kf;
            kf.times = times;
            kf.configurations.resize(robotCount);
            kf.grasps.assign(robotCount, std::nullopt);
            for (std::size_t r = 0; r < robotCount; ++r)
            {
                for (std::size_t j = 0; j < layout.slotOf[r].size(); ++j)
                    kf.configurations[r].push_back(problem.q(x.data(), r, j));
                if (layout.graspTask[r] >= 0)
                {
                    Grasp gr;
                    gr.X_part_tool = problem.graspPose(x.data(), r);
                    gr.face = problem.family[r]
                                  ? problem.family[r]->face
                                  : (r < fixed.grasps.size() && fixed.grasps[r] ? fixed.grasps[r]->face : -1);
                    kf.grasps[r] = gr;
                }
            }
            if (layout.hasHandover)
                kf.X_world_part_handover = problem.handoverPose(x.data());
            problem.lastX.clear();
            problem.evaluate(x.data());
            kf.cost = problem.f;
            return kf;
        }
    };

    bool KeyframeSolver::mayReach(const RobotSpec &robot, const Eigen::Vector3d &p_world, double radius)
    {
        const scene::EndEffector *ee = robot.robot->model().findEndEffector(robot.endEffector);
        if (!ee)
            throw std::invalid_argument("keyframes: unknown end effector '" + robot.endEffector + "'");
        return impl_->mayReach(robot, *ee, p_world, radius);
    }

    std::optional<Keyframes> KeyframeSolver::solve(const Subproblem &sub, const FixedKeyframes &fixed,
                                                   const SwitchTimes &times, std::mt19937_64 &rng,
                                                   const Keyframes *warmStart)
    {
        Impl::Solve run(*impl_, sub, fixed, times, rng, warmStart);
        SolveStats &stats = impl_->stats;
        if (const Failure why = run.prepare())
            return run.fail(*why);
        for (int restart = 0; restart < run.restartLimit; ++restart)
        {
            if (run.budgetSpent())
                break;
            if (!run.chooseGraspFaces(restart))
            {
                stats.failure = "no grasp face left for the taker of the handover";
                break;  // deterministic: every restart would make the same empty choice
            }
            run.sizeProblem();
            run.optimize(run.initialize(restart));
            // ---- decode and re-verify independently ----
            Keyframes kf = run.decode();
            const Verification v = verify(sub, kf);
            if (v.ok)
            {
                stats.failure.clear();  // earlier restarts' verification failures are history
                stats.seconds = run.seconds();
                stats.evaluations = run.problem.evaluations;
                return kf;
            }
            ++stats.verificationFailures;
            stats.failure = v.message;
        }
        stats.evaluations = run.problem.evaluations;
        std::string why = stats.failure.empty() ? "no restart ran" : "no verified solution: " + stats.failure;
        if (!run.budgetNote.empty())
            why += " (" + run.budgetNote + ")";
        return run.fail(why);
    }

    namespace
    {
        /** The first failure found is the verification's message. */
        void noteFailure(Verification &v, const std::string &message)
        {
            if (v.message.empty())
                v.message = message;
        }

        /** Grasp geometry of verify(): the tool point on its face, inside the inset, z against the
            normal; at a handover, the two tools' faces. */
        void verifyGrasps(const Subproblem &sub, const Layout &layout, const Keyframes &kf, const Options &options,
                          Verification &v)
        {
            const std::size_t robotCount = sub.robots.size();
            for (std::size_t r = 0; r < robotCount; ++r)
            {
                if (layout.graspTask[r] < 0)
                    continue;
                const Grasp &gr = *kf.grasps[r];
                if (gr.face < 0 || gr.face > 5)
                {
                    noteFailure(v, "grasp without a face");
                    continue;
                }
                const BoxFace f = boxFaces(sub.part.size)[static_cast<std::size_t>(gr.face)];
                const Eigen::Vector3d p = gr.X_part_tool.translation();
                const Eigen::Vector3d z = gr.X_part_tool.linear().col(2);
                const double zErr = std::acos(std::clamp(-z.dot(f.normal), -1.0, 1.0));
                v.maxAngleError = std::max(v.maxAngleError, zErr);
                if (zErr > options.angleTolerance)
                    noteFailure(v, "grasp axis not against the face normal");
                if (layout.tools[r]->type == scene::EndEffectorType::Vacuum)
                {
                    const double off = std::abs(p.dot(f.normal) - f.centre.dot(f.normal));
                    v.maxPositionError = std::max(v.maxPositionError, off);
                    if (off > options.positionTolerance)
                        noteFailure(v, "vacuum tool point not on the face");
                    if (std::abs(p.dot(f.u)) > std::max(0.0, f.halfU - options.faceInset) + options.positionTolerance ||
                        std::abs(p.dot(f.v)) > std::max(0.0, f.halfV - options.faceInset) + options.positionTolerance)
                        noteFailure(v, "vacuum tool point outside the face (inset)");
                }
                else
                {
                    const Eigen::Vector3d y = gr.X_part_tool.linear().col(1);
                    const double width = std::abs(sub.part.size.dot(y.cwiseAbs()));
                    if (width > layout.tools[r]->maxOpening + options.positionTolerance ||
                        std::abs(p.dot(y)) > options.positionTolerance)
                        noteFailure(v, "two-finger grasp not centred across a side that fits");
                }
            }
            // A handover: both tools hold the part at the same moment, so on different faces, or
            // side by side on one face when both are vacuum tools (the keyframe collision check
            // below keeps the two robots' tools apart).
            if (layout.giver >= 0 && layout.taker >= 0)
            {
                const auto &gg = kf.grasps[static_cast<std::size_t>(layout.giver)];
                const auto &gt = kf.grasps[static_cast<std::size_t>(layout.taker)];
                if (gg && gt && gg->face == gt->face && !vacuumPair(layout, layout.giver, layout.taker))
                    noteFailure(v, "giver and taker hold the part on the same face");
            }
        }

        /** Per keyframe of verify(): joint limits, the tool pose against its target (the worst
            one named), plain collision checks in the world as it is at the switch time, the part
            in the air at a give and at its goal at a place. */
        void verifyKeyframes(const Subproblem &sub, const Layout &layout, const Keyframes &kf, const Options &options,
                             std::vector<Kinematics> &kins, const Problem &problem, Verification &v)
        {
            const std::size_t robotCount = sub.robots.size();
            CollisionWorld &world = *sub.world.world;
            v.minDistance = std::numeric_limits<double>::infinity();
            bool poseMessage = false;  // v.message is a tool-pose failure, worstPose its score
            double worstPose = 0.0;
            for (const Slot &s : layout.slots)
            {
                const std::size_t r = s.robot;
                const RobotModel &m = sub.robots[r].robot->model();
                const Eigen::VectorXd &q = kf.configurations[r][s.task];
                const Eigen::VectorXd viol = (m.lowerLimits() - q).cwiseMax(q - m.upperLimits()).cwiseMax(0.0);
                v.maxLimitViolation = std::max(v.maxLimitViolation, viol.size() ? viol.maxCoeff() : 0.0);
                if (!m.withinLimits(q, options.jointLimitTolerance))
                    noteFailure(v, std::string("joint limits violated at ") + toString(s.kind));
                kins[r].update(q);
                const Eigen::Isometry3d X_tool = kins[r].toolPose(*layout.tools[r]);
                const Eigen::Isometry3d X_t = problem.target(nullptr, s);
                const double pe = (X_tool.translation() - X_t.translation()).norm();
                const double ae = angleBetween(X_tool.linear(), X_t.linear());
                v.maxPositionError = std::max(v.maxPositionError, pe);
                v.maxAngleError = std::max(v.maxAngleError, ae);
                if (pe > options.positionTolerance || ae > options.angleTolerance)
                {
                    // Of several switches off, the message names the worst (in tolerances): a pick a
                    // few mm off after a place out of reach would blame the wrong switch.
                    const double score = std::max(pe / options.positionTolerance, ae / options.angleTolerance);
                    const std::string what = std::string("tool pose off at ") + toString(s.kind) + " (" +
                                             std::to_string(pe * 1000) + " mm, " + std::to_string(ae * 180 / kPi) +
                                             " deg)";
                    if (v.message.empty() || (poseMessage && score > worstPose))
                    {
                        v.message = what;
                        poseMessage = true;
                        worstPose = score;
                    }
                }
                // Plain collision checks in the world as it is at the switch time.
                problem.stage(nullptr, s, true);
                const auto group = sub.world.robotGroups[r]->group();
                const DistanceResult d = world.minDistance(group);
                if (d.found())
                    v.minDistance = std::min(v.minDistance, d.distance);
                if (d.found() && d.distance < -options.verifyPenetration)
                    noteFailure(v, std::string("collision at ") + toString(s.kind) + ": '" + world.bodyName(d.bodyA) +
                                       "' with '" + world.bodyName(d.bodyB) + "'");
                if (world.inCollision(group) && !(d.found() && d.distance >= -options.verifyPenetration))
                    noteFailure(v, std::string("collision (boolean check) at ") + toString(s.kind));
                if (s.kind == TaskKind::HandoverGive)
                {
                    const DistanceResult dp = world.minDistance(sub.world.partBody);
                    if (dp.found() && dp.distance < -options.verifyPenetration)
                        noteFailure(v, "part in the air collides with '" + world.bodyName(dp.bodyB) + "'");
                }
                if (s.kind == TaskKind::Place)
                {
                    for (std::size_t r2 = 0; r2 < robotCount; ++r2)
                        world.setGroupEnabled(sub.world.robotGroups[r2]->group(), false);
                    const DistanceResult dp = world.minDistance(sub.world.partBody);
                    if (dp.found() && dp.distance < -options.goalPenetration)
                        noteFailure(v, "part at its goal penetrates '" + world.bodyName(dp.bodyB) + "'");
                }
                problem.stage(nullptr, s, false);
            }
        }
    }  // namespace

    Verification KeyframeSolver::verify(const Subproblem &sub, const Keyframes &kf) const
    {
        Verification v;
        const Options &options = impl_->options;
        const Layout layout = buildLayout(sub, kf.times, &kf);
        const std::size_t robotCount = sub.robots.size();
        for (std::size_t r = 0; r < robotCount; ++r)
            if (kf.configurations[r].size() != sub.robots[r].tasks.size())
            {
                v.message = "keyframes incomplete for robot " + std::to_string(r);
                return v;
            }
        // Own kinematics (verify is const and must not share the optimizer's workspaces).
        std::vector<Kinematics> kins;
        for (const RobotSpec &rs : sub.robots)
            kins.push_back(rs.robot->makeKinematics());
        Problem problem;  // used only for its staging/target helpers, everything fixed
        problem.sub = &sub;
        problem.layout = &layout;
        problem.opt = &options;
        problem.fixed = &kf;
        problem.partGroup = sub.world.world->bodyGroup(sub.world.partBody);
        problem.family.assign(robotCount, nullptr);
        problem.graspVar.assign(robotCount, {-1, -1, -1});
        problem.fixedGrasp.assign(robotCount, Eigen::Isometry3d::Identity());
        for (std::size_t r = 0; r < robotCount; ++r)
        {
            problem.kin.push_back(&kins[r]);
            problem.toolBodies.push_back(
                rigidToolBodies(*sub.world.robotGroups[r], sub.robots[r].robot->model(), layout.tools[r]->link));
            if (layout.graspTask[r] >= 0)
            {
                if (r >= kf.grasps.size() || !kf.grasps[r])
                {
                    v.message = "missing grasp for robot " + std::to_string(r);
                    return v;
                }
                problem.fixedGrasp[r] = kf.grasps[r]->X_part_tool;
            }
        }
        if (layout.hasHandover)
        {
            if (!kf.X_world_part_handover)
            {
                v.message = "missing handover pose";
                return v;
            }
            problem.fixedHandover = *kf.X_world_part_handover;
        }
        verifyGrasps(sub, layout, kf, options, v);
        verifyKeyframes(sub, layout, kf, options, kins, problem, v);
        v.ok = v.message.empty();
        return v;
    }

    bool KeyframeSolver::placementFeasible(const Subproblem &problem, double t, std::mt19937_64 &rng, int restarts)
    {
        // Sec. IV-D.3 lower bound: is there a placement of the part at its goal by any one robot
        // alone? Solved as "touch the part where it will rest, then retract" (a pick at the goal
        // pose: the same constraints as place + retract, with the grasp free), so no pick has to be
        // reachable. The blocked-goal pre-check of solve() does not run for a pick: done here.
        const Options saved = impl_->options;
        impl_->options.maxRestarts = restarts;
        bool found = false;
        CollisionWorld &world = *problem.world.world;
        if (problem.world.prepareAt)
            problem.world.prepareAt(t);
        for (auto *g : problem.world.robotGroups)
            world.setGroupEnabled(g->group(), false);
        world.setBodyPose(problem.world.partBody, problem.part.X_world_part_goal);
        const DistanceResult d = world.minDistance(problem.world.partBody, 0.0);
        for (auto *g : problem.world.robotGroups)
            world.setGroupEnabled(g->group(), true);
        if (d.found() && d.distance < -saved.goalPenetration)
            return false;
        for (std::size_t r = 0; r < problem.robots.size() && !found; ++r)
        {
            Subproblem one;
            one.part = problem.part;
            one.part.X_world_part_start = problem.part.X_world_part_goal;
            RobotSpec rs = problem.robots[r];
            rs.tasks = {TaskKind::Pick, TaskKind::Retract};
            one.robots = {rs};
            one.world = problem.world;
            one.world.robotGroups = {problem.world.robotGroups[r]};
            if (!mayReach(rs, problem.part.X_world_part_goal.translation(), 0.5 * problem.part.size.norm()))
                continue;
            found = solve(one, SwitchTimes{{t, t}}, rng).has_value();
        }
        impl_->options = saved;
        return found;
    }
}  // namespace stamp::keyframes
