// SPDX-License-Identifier: BSD-3-Clause
// The makespan lower bound of benchmarks/README.md. Every time below is a lower bound on the time
// between two instants of any valid plan (an initial pose, a pick, a place), derived from what
// the validator enforces; the bound combines them so that only facts of every plan are used.
#include "MakespanBound.h"

#include <stamp/tamp/BoxGeometry.h>

#include <stamp/scene/Kinematics.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace stamp::benchmarks
{
    namespace
    {
        using namespace stamp::tamp;
        constexpr double kInf = std::numeric_limits<double>::infinity();

        /** The joints from the root link to the tool link, root side first. */
        std::vector<int> toolPath(const scene::RobotModel &model, const scene::EndEffector &ee)
        {
            std::vector<int> path;
            for (int link = ee.link; link >= 0 && model.link(link).parentJoint >= 0;)
            {
                const int j = model.link(link).parentJoint;
                path.push_back(j);
                link = model.joint(j).parentLink;
            }
            std::reverse(path.begin(), path.end());
            return path;
        }

        bool parallel(const Eigen::Vector3d &a, const Eigen::Vector3d &b)
        {
            return a.cross(b).norm() <= 1e-9;
        }

        /** Where the tool point can be relative to an axis line (unit direction n) through the
            origin of some frame of the chain, over all joint positions within the limits.
            Walking tool-wards from that frame, as long as every joint rotation passed is about
            an axis parallel to n, n is the same known vector in each link frame, so an offset t
            of that frame moves the point by exactly n.t along the axis and by |t - (n.t) n|
            across it. The first rotation about another axis happens at a point S (that joint's
            origin): S's offset along n lies in [zLo, zHi] and its distance from the line is at
            most rS; beyond S only the lengths are known: |tool - S| <= length. */
        struct AxisReach
        {
            double zLo{0.0}, zHi{0.0};
            double rS{0.0};
            double length{0.0};

            /** Largest distance of the tool point from the axis line. */
            double maxDistance() const { return rS + length; }
            /** The same when the tool point's offset along n lies in [lo, hi]: |tool - S| <= length
                and the offsets along n of S and the tool differ by at least `gap`, so the part of
                tool - S across the axis is at most sqrt(length^2 - gap^2). */
            double maxDistanceAt(double lo, double hi) const
            {
                const double gap = std::max({0.0, lo - zHi, zLo - hi});
                return rS + std::sqrt(std::max(0.0, length * length - gap * gap));
            }
        };

        AxisReach reachFrom(const scene::RobotModel &model, const std::vector<int> &path, std::size_t first,
                            Eigen::Vector3d n, const Eigen::Vector3d &toolOffset, double extra, double limitTolerance)
        {
            AxisReach r;
            bool broken = false;
            const auto offset = [&](const Eigen::Vector3d &t) {
                if (broken)
                {
                    r.length += t.norm();
                    return;
                }
                const double along = n.dot(t);
                r.zLo += along;
                r.zHi += along;
                r.rS += (t - along * n).norm();
            };
            for (std::size_t k = first; k < path.size(); ++k)
            {
                const scene::Joint &joint = model.joint(path[k]);
                offset(joint.X_parent_joint.translation());
                if (!broken)
                    n = joint.X_parent_joint.linear().transpose() * n;  // n in the joint frame
                if (!joint.isActive())
                    continue;
                if (joint.type == scene::JointType::Prismatic)
                {
                    // q * axis with q in [lower, upper] (joint limits hold up to the tolerance).
                    const double lo = joint.lower - limitTolerance, hi = joint.upper + limitTolerance;
                    const double travel = std::max(std::abs(lo), std::abs(hi));
                    if (broken)
                        r.length += travel;
                    else
                    {
                        const double c = n.dot(joint.axis);
                        r.zLo += std::min(lo * c, hi * c);
                        r.zHi += std::max(lo * c, hi * c);
                        r.rS += travel * (joint.axis - c * n).norm();
                    }
                }
                else if (!broken && !parallel(joint.axis, n))
                    broken = true;  // S is this joint's origin
            }
            offset(toolOffset);
            // A point within `extra` of the tool origin, in any direction: S is the tool origin at
            // the latest.
            broken = true;
            r.length += extra;
            return r;
        }

        /** Sum over the chain's joints of |column of the point's Jacobian| times a weight per
            joint (its velocity limit for a speed, 1 for a drift): prismatic columns have norm 1,
            a revolute column's linear part is axis x r, whose norm is the point's distance from
            the joint axis (AxisReach). The leading prismatic joints (a mobile base), when their
            directions are orthonormal, move the point by a vector of norm sqrt(sum qdot_k^2). */
        struct ChainSums
        {
            double speed{0.0};  ///< m/s: the point's speed bound
            double drift{0.0};  ///< m of point motion per unit of every joint's drift (rad or m)
        };

        /** The leading run of fixed and prismatic joints of a tool chain \a path (root first):
            the prismatic joints, their directions in the root frame, the frame after the run
            at zero joint values (prismatic joints do not rotate) and where in \a path the run
            ends (the first other active joint). */
        struct LeadingPrismatic
        {
            std::vector<int> joints;
            std::vector<Eigen::Vector3d> directions;
            Eigen::Isometry3d X_root_anchor{Eigen::Isometry3d::Identity()};
            std::size_t end{0};
        };

        LeadingPrismatic leadingPrismatic(const scene::RobotModel &model, const std::vector<int> &path)
        {
            LeadingPrismatic lead;
            for (; lead.end < path.size(); ++lead.end)
            {
                const scene::Joint &joint = model.joint(path[lead.end]);
                if (joint.isActive() && joint.type != scene::JointType::Prismatic)
                    break;
                lead.X_root_anchor = lead.X_root_anchor * joint.X_parent_joint;
                if (joint.isActive())
                {
                    lead.joints.push_back(path[lead.end]);
                    lead.directions.push_back(lead.X_root_anchor.linear() * joint.axis);
                }
            }
            return lead;
        }

        ChainSums chainSums(const scene::RobotModel &model, const scene::EndEffector &ee, double extra,
                            double limitTolerance)
        {
            const std::vector<int> path = toolPath(model, ee);
            const Eigen::Vector3d toolOffset = ee.X_link_tool.translation();
            const LeadingPrismatic lead = leadingPrismatic(model, path);
            const std::vector<Eigen::Vector3d> &directions = lead.directions;
            std::vector<double> speeds;
            for (const int j : lead.joints)
                speeds.push_back(model.joint(j).maxVelocity);
            std::size_t k = lead.end;
            bool orthonormal = true;
            for (std::size_t a = 0; a < directions.size(); ++a)
                for (std::size_t b = a + 1; b < directions.size(); ++b)
                    orthonormal = orthonormal && std::abs(directions[a].dot(directions[b])) <= 1e-9;
            ChainSums s;
            double squares = 0.0;
            for (const double v : speeds)
            {
                squares += v * v;
                s.speed += orthonormal ? 0.0 : v;
            }
            if (orthonormal)
                s.speed += std::sqrt(squares);
            s.drift += orthonormal ? std::sqrt(static_cast<double>(speeds.size())) : static_cast<double>(speeds.size());
            for (; k < path.size(); ++k)
            {
                const scene::Joint &joint = model.joint(path[k]);
                if (!joint.isActive())
                    continue;
                if (joint.type == scene::JointType::Prismatic)
                {
                    s.speed += joint.maxVelocity;
                    s.drift += 1.0;
                    continue;
                }
                // Joint k's axis in its child frame is joint.axis (a rotation leaves its axis).
                const double radius =
                    reachFrom(model, path, k + 1, joint.axis, toolOffset, extra, limitTolerance).maxDistance();
                s.speed += joint.maxVelocity * radius;
                s.drift += radius;
            }
            return s;
        }

        /** A planar mobile base: the leading active joints of the tool's chain are exactly two
            prismatic joints with orthonormal directions u1, u2 (world frame). The base anchor
            (the frame after them) is at o + q1 u1 + q2 u2, so its plane coordinates
            c(x) = (u1.(x - o), u2.(x - o)) are the joint values (q1, q2); its height
            h(x) = n.(x - o), n = u1 x u2, is constant. `reach` bounds the tool's distance from
            the anchor's vertical line n (AxisReach). */
        struct PlanarBase
        {
            bool present{false};
            Eigen::Vector3d u1, u2, n, o;
            int q1{-1}, q2{-1};  ///< indices in q
            Eigen::Vector2d speed{Eigen::Vector2d::Zero()};
            AxisReach reach;

            Eigen::Vector2d coordinates(const Eigen::Vector3d &x) const
            {
                return Eigen::Vector2d(u1.dot(x - o), u2.dot(x - o));
            }
        };

        PlanarBase planarBase(const RobotSetup &robot, const scene::EndEffector &ee, double limitTolerance)
        {
            const scene::RobotModel &model = *robot.model;
            const std::vector<int> path = toolPath(model, ee);
            PlanarBase base;
            const LeadingPrismatic lead = leadingPrismatic(model, path);
            const std::vector<int> &prismatic = lead.joints;
            const std::vector<Eigen::Vector3d> &directions = lead.directions;
            const Eigen::Isometry3d &X = lead.X_root_anchor;
            const std::size_t k = lead.end;
            if (prismatic.size() != 2 || std::abs(directions[0].dot(directions[1])) > 1e-9)
                return base;
            base.present = true;
            const Eigen::Vector3d nRoot = directions[0].cross(directions[1]);
            // The anchor frame's orientation is X.linear() (prismatic joints do not rotate).
            base.reach = reachFrom(model, path, k, X.linear().transpose() * nRoot, ee.X_link_tool.translation(), 0.0,
                                   limitTolerance);
            const Eigen::Matrix3d R = robot.X_world_base.linear();
            base.u1 = R * directions[0];
            base.u2 = R * directions[1];
            base.n = R * nRoot;
            base.o = robot.X_world_base * X.translation();
            base.q1 = model.joint(prismatic[0]).index;
            base.q2 = model.joint(prismatic[1]).index;
            base.speed = Eigen::Vector2d(model.joint(prismatic[0]).maxVelocity, model.joint(prismatic[1]).maxVelocity);
            return base;
        }

        /** An oriented box seen from a planar base: a rectangle in the base's plane coordinates
            (centre, half sizes along u1 and u2) and its height interval. */
        struct Footprint
        {
            Eigen::Vector2d centre{Eigen::Vector2d::Zero()};
            Eigen::Vector2d half{Eigen::Vector2d::Zero()};
            double lo{0.0}, hi{0.0};
            double reach{0.0};  ///< the base reach at these heights
        };

        double extent(const Eigen::Vector3d &u, const OrientedBox &box)
        {
            const Eigen::Matrix3d &R = box.X_world_box.linear();
            double e = 0.0;
            for (int k = 0; k < 3; ++k)
                e += std::abs(u.dot(R.col(k))) * box.half[k];
            return e;
        }

        Footprint footprint(const PlanarBase &base, const OrientedBox &box)
        {
            Footprint f;
            const Eigen::Vector3d c = box.X_world_box.translation();
            f.centre = base.coordinates(c);
            f.half = Eigen::Vector2d(extent(base.u1, box), extent(base.u2, box));
            const double h = base.n.dot(c - base.o), e = extent(base.n, box);
            f.lo = h - e;
            f.hi = h + e;
            f.reach = base.reach.maxDistanceAt(f.lo, f.hi);
            return f;
        }

        OrientedBox grown(OrientedBox box, double by)
        {
            box.half.array() += by;
            return box;
        }

        /** Per robot, what its legs need. */
        struct RobotTerms
        {
            bool picks{false}, carries{false}, holds{false};
            double toolSpeed{0.0};  ///< m/s, velocity tolerance included
            double toolSlack{0.0};  ///< m the tool may drift beyond its speed over a whole plan
            Eigen::Vector3d tool0;  ///< world, initial configuration
            PlanarBase base;
            Eigen::Vector2d q0{Eigen::Vector2d::Zero()};  ///< initial base coordinates
            Eigen::Vector2d baseSpeed{Eigen::Vector2d::Zero()};
            double baseSlack{0.0};               ///< m the base may drift beyond its speeds over a whole plan
            std::vector<Footprint> start, goal;  ///< per part (with a planar base)
        };

        /** Min-cost assignment of every row to a distinct column (rows <= columns), Hungarian
            method with potentials (Kuhn-Munkres, O(rows^2 columns)). */
        double assignmentCost(const std::vector<std::vector<double>> &cost)
        {
            const std::size_t n = cost.size();
            if (n == 0)
                return 0.0;
            const std::size_t m = cost.front().size();
            std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
            std::vector<std::size_t> p(m + 1, 0), way(m + 1, 0);
            for (std::size_t i = 1; i <= n; ++i)
            {
                p[0] = i;
                std::size_t j0 = 0;
                std::vector<double> minv(m + 1, kInf);
                std::vector<bool> used(m + 1, false);
                do
                {
                    used[j0] = true;
                    const std::size_t i0 = p[j0];
                    double delta = kInf;
                    std::size_t j1 = 0;
                    for (std::size_t j = 1; j <= m; ++j)
                        if (!used[j])
                        {
                            const double cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
                            if (cur < minv[j])
                            {
                                minv[j] = cur;
                                way[j] = j0;
                            }
                            if (minv[j] < delta)
                            {
                                delta = minv[j];
                                j1 = j;
                            }
                        }
                    for (std::size_t j = 0; j <= m; ++j)
                        if (used[j])
                        {
                            u[p[j]] += delta;
                            v[j] -= delta;
                        }
                        else
                            minv[j] -= delta;
                    j0 = j1;
                } while (p[j0] != 0);
                do
                {
                    const std::size_t j1 = way[j0];
                    p[j0] = p[j1];
                    j0 = j1;
                } while (j0 != 0);
            }
            double total = 0.0;
            for (std::size_t j = 1; j <= m; ++j)
                if (p[j] != 0)
                    total += cost[p[j] - 1][j - 1];
            return total;
        }
    }  // namespace

    double toolSpeedBound(const scene::RobotModel &model, const std::string &endEffector, double extra)
    {
        return chainSums(model, model.endEffector(endEffector), extra, 0.0).speed;
    }

    double baseTravelTime(const Eigen::Vector2d &d, const Eigen::Vector2d &a, double r, const Eigen::Vector2d &v)
    {
        // After time s the coordinates have moved by a vector of the box [-s v, s v]; the move
        // must reach the target set, i.e. the box around d with half sizes a + s v must come
        // within r of the origin. The squared gap decreases with s: bisect, keep the infeasible
        // end (a lower bound).
        const auto gap2 = [&](double s) {
            const double x = std::max(0.0, std::abs(d.x()) - a.x() - s * v.x());
            const double y = std::max(0.0, std::abs(d.y()) - a.y() - s * v.y());
            return x * x + y * y;
        };
        const double r2 = std::max(0.0, r) * std::max(0.0, r);
        if (gap2(0.0) <= r2)
            return 0.0;
        double lo = 0.0, hi = std::max((std::abs(d.x()) - a.x()) / v.x(), (std::abs(d.y()) - a.y()) / v.y());
        for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, hi); ++i)
        {
            const double mid = 0.5 * (lo + hi);
            (gap2(mid) <= r2 ? hi : lo) = mid;
        }
        return lo;
    }

    std::size_t extraPhases(const tamp::Plan &plan)
    {
        std::size_t extra = 0;
        for (const std::vector<scene::PartPhase> &phases : plan.partPhases)
            extra += phases.size() > 3 ? phases.size() - 3 : 0;
        return extra;
    }

    namespace
    {
        /** A part with P phases changes phase P - 1 times and rests within the tolerance of its
            start and its goal: P + 1 pose jumps of at most the position tolerance each, and
            P <= 3 + the plan's extra phases. */
        double jumps(std::size_t extraPhases, double positionTolerance)
        {
            return (4.0 + static_cast<double>(extraPhases)) * positionTolerance;
        }
    }  // namespace

    double MakespanBound::singleShared(std::size_t extraPhases) const
    {
        // A part that moved farther than its jumps was carried, so it was picked after its approach.
        const double j = jumps(extraPhases, positionTolerance);
        double b = 0.0;
        for (const PartBound &p : parts)
            if (p.partSpeed > 0.0 && p.distance > j)
                b = std::max(b, p.approach + (p.distance - j) / p.partSpeed);
        return b;
    }

    double MakespanBound::carryShare(std::size_t extraPhases) const
    {
        const double j = jumps(extraPhases, positionTolerance);
        double sum = 0.0;
        for (const PartBound &p : parts)
            if (p.partSpeed > 0.0)
                sum += std::max(0.0, p.distance - j) / p.partSpeed;
        return holders > 0 ? sum / static_cast<double>(holders) : 0.0;
    }

    double MakespanBound::orderFree(std::size_t extraPhases) const
    {
        const double shared = std::max(singleShared(extraPhases), carryShare(extraPhases));
        if (extraPhases > 0 || !oneCarrierPossible)
            return shared;
        return std::max({single, workShare, shared});
    }

    double MakespanBound::value(std::size_t extraPhases) const
    {
        const double free = orderFree(extraPhases);
        if (extraPhases > 0 || !oneCarrierPossible)
            return free;
        return std::max(free, chain);
    }

    namespace
    {
        /** What the validator lets every plan give away (see BoundOptions). */
        struct Slack
        {
            double grasp{0.0};     ///< m: the tool origin off the part's true surface
            double posTol{0.0};    ///< m per phase change
            double angTol{0.0};    ///< rad per phase change
            double vFactor{1.0};   ///< relative velocity slack
            double drift{0.0};     ///< rad or m per joint over a whole plan
            double limitTol{0.0};  ///< joint limits
        };

        Slack slackOf(const tamp::Problem &problem, const BoundOptions &options)
        {
            const ValidationOptions &vo = options.validation;
            Slack s;
            s.grasp = vo.graspTolerance + problem.contactSkin;
            s.posTol = vo.positionTolerance;
            s.angTol = vo.angleTolerance;
            s.vFactor = 1.0 + vo.velocityTolerance;
            // Per joint: the absolute velocity slack of every segment, and the initial configuration.
            s.drift = static_cast<double>(options.maxTrajectoryPoints) * vo.velocitySlack + vo.configurationTolerance;
            s.limitTol = vo.jointLimitTolerance;
            return s;
        }

        /** Where the tool can be at a pick and at a place of each part, and how far one grasp
            must move it between them. */
        struct PartBoxes
        {
            std::vector<OrientedBox> startBox, goalBox;
            std::vector<Eigen::Vector3d> half;  ///< bounding box half sizes grown by the grasp slack
            std::vector<double> he;             ///< |half|: the farthest a grasp point is from the origin
            std::vector<double> carryTool;      ///< m: least tool motion of one carrier, one grasp
        };

        PartBoxes partBoxes(const std::vector<Part> &parts, const Slack &s)
        {
            // At the pick, the part's carried pose is within posTol / angTol of its resting pose,
            // which is within the same of the start pose (2 posTol, rotation by <= 2 angTol); the
            // same at the place. The tool origin is e = X_part_ee in the carried part's frame, within
            // `grasp` of the true surface, so inside the bounding box grown by `grasp`: |e| <= he.
            // Hence the tool lies in the nominal box grown by grasp + sigma, sigma = 2 posTol +
            // 2 sin(angTol) he (a point at |e| <= he moves by <= 2 sin(angle / 2) he).
            const std::size_t n = parts.size();
            PartBoxes p;
            p.startBox.resize(n);
            p.goalBox.resize(n);
            p.half.resize(n);
            p.he.resize(n);
            p.carryTool.resize(n);
            for (std::size_t j = 0; j < n; ++j)
            {
                p.half[j] = boundingBox(parts[j].shape, Eigen::Isometry3d::Identity()).half.array() + s.grasp;
                p.he[j] = p.half[j].norm();
                const double sigma = 2.0 * s.posTol + 2.0 * std::sin(s.angTol) * p.he[j];
                p.startBox[j] = grown(parts[j].startBox(), s.grasp + sigma);
                p.goalBox[j] = grown(parts[j].goalBox(), s.grasp + sigma);
                // One carrier, one grasp: the tool moves from X's e to X'g e, i.e. by
                // dp + (R'g - R's) e, with |dp - (pg - ps)| <= 4 posTol and R' within 2 sin(angTol)
                // (operator norm) of the nominal R. For the unit c = (pg - ps) / |pg - ps|,
                // |dp + M e| >= c.(dp + M e) >= |pg - ps| - 4 posTol - sum_k |(M^T c)_k| half_k - |dM e|.
                const Eigen::Vector3d dp = parts[j].X_world_goal.translation() - parts[j].X_world_start.translation();
                const Eigen::Matrix3d M = parts[j].X_world_goal.linear() - parts[j].X_world_start.linear();
                double d = dp.norm() - 4.0 * s.posTol - 4.0 * std::sin(s.angTol) * p.he[j];
                if (dp.norm() > 0.0)
                    d -= (M.transpose() * dp.normalized()).cwiseAbs().dot(p.half[j]);
                p.carryTool[j] = std::max(0.0, d);
            }
            return p;
        }

        RobotTerms robotTerms(const RobotSetup &setup, const PartBoxes &boxes, const Slack &s)
        {
            RobotTerms t;
            t.picks = setup.can("pick");
            t.carries = setup.can("pick") && setup.can("place");
            t.holds = setup.can("pick") || setup.can("place") || setup.can("handover");
            const scene::EndEffector &ee = setup.model->endEffector(setup.endEffectorName());
            const ChainSums sums = chainSums(*setup.model, ee, 0.0, s.limitTol);
            t.toolSpeed = sums.speed * s.vFactor;
            t.toolSlack = s.drift * sums.drift;
            scene::Kinematics fk(setup.model, setup.X_world_base);
            const Eigen::VectorXd q0 = setup.initialConfiguration();
            fk.update(q0);
            t.tool0 = fk.toolPose(ee).translation();
            t.base = planarBase(setup, ee, s.limitTol);
            if (t.base.present)
            {
                t.q0 = Eigen::Vector2d(q0[t.base.q1], q0[t.base.q2]);
                t.baseSpeed = t.base.speed * s.vFactor;
                t.baseSlack = s.drift * std::sqrt(2.0);
                for (std::size_t j = 0; j < boxes.startBox.size(); ++j)
                {
                    t.start.push_back(footprint(t.base, boxes.startBox[j]));
                    t.goal.push_back(footprint(t.base, boxes.goalBox[j]));
                }
            }
            return t;
        }

        /** The legs of one robot r, each a max of two lower bounds on the same interval. Tool: the
            tool origin moves at most toolSpeed (plus its drift over the plan). Base: the tool is
            within base.reach (at its height) of the anchor's vertical line, so the anchor must
            move its plane coordinates into the target set, one axis at its own speed. */
        class Legs
        {
        public:
            Legs(const std::vector<Part> &parts, const PartBoxes &boxes, const Slack &slack)
              : parts_(parts), boxes_(boxes), slack_(slack)
            {
                const std::size_t n = parts.size();
                gap_.assign(n, std::vector<double>(n, 0.0));
                for (std::size_t i = 0; i < n; ++i)
                    for (std::size_t j = 0; j < n; ++j)
                        if (i != j)
                            gap_[i][j] = std::max(0.0, signedDistance(boxes.goalBox[i], boxes.startBox[j]));
            }

            /** From the initial configuration to a pick of part j. */
            double approach(const RobotTerms &t, std::size_t j) const
            {
                double time = toolTime(t, pointBoxDistance(t.tool0, boxes_.startBox[j]));
                if (t.base.present)
                {
                    const Footprint &f = t.start[j];
                    time = std::max(time, baseTravelTime(f.centre - t.q0, f.half, f.reach + t.baseSlack, t.baseSpeed));
                }
                return time;
            }

            /** From the pick of part j to its place, the same robot holding it throughout. */
            double carry(const RobotTerms &t, std::size_t j) const
            {
                double time = toolTime(t, boxes_.carryTool[j]);
                if (!t.base.present)
                    return time;
                // The tool moves by dp + (R'g - R's) e: (pg - ps) + a zonotope (the box of e
                // through M = Rg - Rs, enclosed in its rectangle of plane coordinates) + a ball of
                // the tolerances; the anchor moves by that minus the tool's offsets from it.
                const Part &part = parts_[j];
                const Eigen::Vector3d dp = part.X_world_goal.translation() - part.X_world_start.translation();
                const Eigen::Matrix3d M = part.X_world_goal.linear() - part.X_world_start.linear();
                const Eigen::Vector3d &half = boxes_.half[j];
                Eigen::Vector2d zonotope = Eigen::Vector2d::Zero();
                for (int k = 0; k < 3; ++k)
                {
                    zonotope.x() += std::abs(t.base.u1.dot(M.col(k))) * half[k];
                    zonotope.y() += std::abs(t.base.u2.dot(M.col(k))) * half[k];
                }
                const double ball = 4.0 * slack_.posTol + 4.0 * std::sin(slack_.angTol) * boxes_.he[j];
                const Eigen::Vector2d d(t.base.u1.dot(dp), t.base.u2.dot(dp));
                return std::max(
                    time,
                    baseTravelTime(d, zonotope, t.start[j].reach + t.goal[j].reach + ball + t.baseSlack, t.baseSpeed));
            }

            /** From the place of part i to the pick of part j (empty tool). */
            double empty(const RobotTerms &t, std::size_t i, std::size_t j) const
            {
                double time = toolTime(t, gap_[i][j]);
                if (t.base.present)
                {
                    const Footprint &from = t.goal[i], &to = t.start[j];
                    time = std::max(time, baseTravelTime(to.centre - from.centre, to.half + from.half,
                                                         to.reach + from.reach + t.baseSlack, t.baseSpeed));
                }
                return time;
            }

        private:
            static double toolTime(const RobotTerms &t, double distance)
            {
                return std::max(0.0, distance - t.toolSlack) / t.toolSpeed;
            }

            const std::vector<Part> &parts_;
            const PartBoxes &boxes_;
            Slack slack_;
            std::vector<std::vector<double>> gap_;  ///< distance from goal box i to start box j
        };

        /** The per-part terms and (a); returns the sum of the shortest carries (for (b)). */
        double partTerms(const tamp::Problem &problem, const std::vector<RobotTerms> &robots, const Legs &legs,
                         const PartBoxes &boxes, const Slack &s, MakespanBound &b)
        {
            const std::vector<Part> &parts = problem.building.parts;
            const std::size_t n = parts.size();
            b.parts.resize(n);
            double carrySum = 0.0;
            for (std::size_t j = 0; j < n; ++j)
            {
                PartBound &p = b.parts[j];
                p.distance = (parts[j].X_world_goal.translation() - parts[j].X_world_start.translation()).norm();
                // Without extra phases a part rests, is carried, rests; one that is never carried
                // moves by at most its 4 jumps (and turns by at most 4 angle tolerances).
                const Eigen::AngleAxisd turn(parts[j].X_world_start.linear().transpose() *
                                             parts[j].X_world_goal.linear());
                p.mustCarry = p.distance > 4.0 * s.posTol || std::abs(turn.angle()) > 4.0 * s.angTol;
                double firstPick = kInf, firstPlace = kInf, shortestCarry = kInf, partSlack = 0.0;
                for (std::size_t r = 0; r < robots.size(); ++r)
                {
                    const RobotTerms &t = robots[r];
                    const RobotSetup &setup = problem.robots[r];
                    if (t.holds)
                    {
                        // Any number of carriers: the held part's origin (within he of the tool)
                        // moves at most this fast, and it may drift with the joints by this much.
                        const ChainSums cs = chainSums(*setup.model, setup.model->endEffector(setup.endEffectorName()),
                                                       boxes.he[j], s.limitTol);
                        p.partSpeed = std::max(p.partSpeed, cs.speed * s.vFactor);
                        partSlack = std::max(partSlack, s.drift * cs.drift);
                    }
                    if (!t.picks)
                        continue;
                    const double a = legs.approach(t, j);
                    firstPick = std::min(firstPick, a);
                    if (t.carries)
                    {
                        const double c = legs.carry(t, j);
                        shortestCarry = std::min(shortestCarry, c);
                        firstPlace = std::min(firstPlace, a + c);
                    }
                }
                p.distance = std::max(0.0, p.distance - partSlack);
                p.approach = std::isfinite(firstPick) ? firstPick : 0.0;
                if (!std::isfinite(firstPlace))
                {
                    b.oneCarrierPossible = false;
                    continue;
                }
                p.carry = shortestCarry;
                p.firstPlace = firstPlace;
                if (!p.mustCarry)
                    continue;
                b.single = std::max(b.single, firstPlace);
                carrySum += shortestCarry;
            }
            return carrySum;
        }

        /** (b): each part's empty trip, one predecessor each. A carrier's parts are held one
            after the other; before each pick the robot comes from its initial pose (its first
            part) or from the goal of the part it placed before. So every part gets a distinct
            predecessor among the carriers' initial poses and the other parts' goals, and the
            carriers' busy times sum to at least the carries plus these trips; dropping the other
            constraints (one sequence per robot, no cycles) only lowers the minimum. */
        void workShareTerm(const std::vector<RobotTerms> &robots, const Legs &legs, double carrySum, MakespanBound &b)
        {
            if (!b.oneCarrierPossible || b.carriers == 0)
                return;
            std::vector<std::size_t> carrierIndex;
            for (std::size_t r = 0; r < robots.size(); ++r)
                if (robots[r].carries)
                    carrierIndex.push_back(r);
            const std::size_t mc = carrierIndex.size();
            // Rows: the parts that must be carried; columns: their goals, then the carriers.
            std::vector<std::size_t> moved;
            for (std::size_t j = 0; j < b.parts.size(); ++j)
                if (b.parts[j].mustCarry)
                    moved.push_back(j);
            const std::size_t nm = moved.size();
            const double forbidden = 1e12;  // a part is not its own predecessor
            std::vector<std::vector<double>> cost(nm, std::vector<double>(nm + mc, forbidden));
            for (std::size_t row = 0; row < nm; ++row)
                for (std::size_t k = 0; k < mc; ++k)
                {
                    const RobotTerms &t = robots[carrierIndex[k]];
                    cost[row][nm + k] = legs.approach(t, moved[row]);
                    for (std::size_t col = 0; col < nm; ++col)
                        if (col != row)
                            cost[row][col] = std::min(cost[row][col], legs.empty(t, moved[col], moved[row]));
                }
            b.emptyTrips = assignmentCost(cost);
            b.workShare = (carrySum + b.emptyTrips) / static_cast<double>(mc);
        }

        /** (c): the support chains (MakespanBound::chain). Parts are taken lowest goal first, so
            that every support (lower by more than the support tolerance) has its bound L before
            the parts it holds up. */
        class ChainSearch
        {
        public:
            ChainSearch(const tamp::Problem &problem, const std::vector<RobotTerms> &robots, const Legs &legs,
                        const MakespanBound &b, std::size_t budget)
              : legs_(legs), budget_(budget)
            {
                const std::size_t n = b.parts.size();
                n_ = n;
                for (std::size_t r = 0; r < robots.size(); ++r)
                    if (robots[r].carries)
                        carriers_.push_back(&robots[r]);
                window_ = carriers_.size() + 1;
                own_.assign(n, 0.0);
                moved_.assign(n, false);
                for (std::size_t j = 0; j < n; ++j)
                {
                    moved_[j] = b.parts[j].mustCarry;
                    own_[j] = moved_[j] ? b.parts[j].firstPlace : 0.0;
                }
                first_.assign(carriers_.size(), std::vector<double>(n, 0.0));
                carry_.assign(carriers_.size(), std::vector<double>(n, 0.0));
                for (std::size_t k = 0; k < carriers_.size(); ++k)
                    for (std::size_t j = 0; j < n; ++j)
                    {
                        carry_[k][j] = legs.carry(*carriers_[k], j);
                        first_[k][j] = legs.approach(*carriers_[k], j) + carry_[k][j];
                    }
                // Sup(j): the neighbours that alone make j supported (isSupported is "some placed
                // neighbour below"), in the graph the validator builds.
                const AssemblyGraph graph = assemblyGraph(problem);
                supports_.assign(n, {});
                grounded_.assign(n, false);
                PlacedSet placed = graph.nothingPlaced();
                for (std::size_t j = 0; j < n; ++j)
                {
                    grounded_[j] = graph.touchesGround(j);
                    if (grounded_[j])
                        continue;
                    for (const std::size_t o : graph.neighbours(j))
                    {
                        placed[o] = true;
                        if (graph.isSupported(j, placed))
                            supports_[j].push_back(o);
                        placed[o] = false;
                    }
                }
                order_.resize(n);
                for (std::size_t j = 0; j < n; ++j)
                    order_[j] = j;
                std::vector<double> bottom(n);
                for (std::size_t j = 0; j < n; ++j)
                    bottom[j] = problem.building.parts[j].goalBox().minZ();
                std::stable_sort(order_.begin(), order_.end(),
                                 [&](std::size_t x, std::size_t y) { return bottom[x] < bottom[y]; });
            }

            void run(MakespanBound &b)
            {
                L_.assign(n_, 0.0);
                left_ = budget_;  // path steps for all parts together
                exhausted_ = false;
                b.supports = supports_;
                b.chainWindow = window_;
                for (const std::size_t j : order_)
                {
                    L_[j] = own_[j];
                    if (grounded_[j] || supports_[j].empty())
                        continue;  // on the ground (or no valid plan at all): its own trip only
                    current_ = j;
                    double best = kInf;
                    std::vector<std::size_t> path{j};
                    if (!exhausted_)
                        walk(path, best);
                    if (exhausted_)
                    {
                        // Out of path steps (here or for an earlier part): the one-step chain (some
                        // support is placed no later).
                        best = kInf;
                        for (const std::size_t s : supports_[j])
                            best = std::min(best, L_[s]);
                        b.chainCapped = true;
                    }
                    L_[j] = std::max(own_[j], best);
                }
                b.chainSteps = budget_ - left_;
                b.chain = 0.0;
                for (std::size_t j = 0; j < n_; ++j)
                {
                    b.parts[j].chain = L_[j];
                    b.chain = std::max(b.chain, L_[j]);
                }
            }

        private:
            /** Every support path from current_ downwards, cut at window_ parts or at the ground;
                best = the least path value (a lower bound for the plan's own path). */
            void walk(std::vector<std::size_t> &path, double &best)
            {
                if (left_ == 0)
                {
                    exhausted_ = true;
                    return;
                }
                --left_;
                const std::size_t top = path.back();
                if (path.size() == window_ || grounded_[top] || supports_[top].empty())
                {
                    best = std::min(best, pathValue(path));
                    return;
                }
                for (const std::size_t s : supports_[top])
                {
                    if (best <= own_[current_] || exhausted_)
                        return;  // the part's own trip already dominates every further path
                    path.push_back(s);
                    walk(path, best);
                    path.pop_back();
                }
            }

            /** (Z) every part of the path is placed no later than its first; (W) with window_
                moved parts two share a carrier, the deeper one a placed first. */
            double pathValue(const std::vector<std::size_t> &path)
            {
                double z = own_[path[0]];
                for (std::size_t i = 1; i < path.size(); ++i)
                    z = std::max(z, L_[path[i]]);
                if (path.size() < window_)
                    return z;
                for (const std::size_t p : path)
                    if (!moved_[p])
                        return z;
                double w = kInf;
                for (std::size_t ia = 1; ia < path.size(); ++ia)
                    for (std::size_t ib = 0; ib < ia; ++ib)
                    {
                        const double later = ib == 0 ? own_[path[0]] : L_[path[ib]];
                        w = std::min(w, std::max(later, cycle(path[ia], path[ib])));
                    }
                return std::max(z, w);
            }

            /** Earliest place of b after a, both by one carrier R: min over R of
                max(L_a, approach_R(a) + carry_R(a)) + empty_R(a, b) + carry_R(b). */
            double cycle(std::size_t a, std::size_t b)
            {
                const std::size_t key = a * n_ + b;
                const auto it = cycles_.find(key);
                if (it != cycles_.end())
                    return it->second;
                double c = kInf;
                for (std::size_t k = 0; k < carriers_.size(); ++k)
                    c = std::min(c, std::max(L_[a], first_[k][a]) + legs_.empty(*carriers_[k], a, b) + carry_[k][b]);
                cycles_.emplace(key, c);
                return c;
            }

            const Legs &legs_;
            std::size_t budget_, left_{0}, n_{0}, window_{1}, current_{0};
            bool exhausted_{false};
            std::vector<const RobotTerms *> carriers_;
            std::vector<double> own_, L_;
            std::vector<bool> moved_, grounded_;
            std::vector<std::vector<double>> first_, carry_;  ///< per carrier and part
            std::vector<std::vector<std::size_t>> supports_;
            std::vector<std::size_t> order_;
            std::unordered_map<std::size_t, double> cycles_;
        };
    }  // namespace

    MakespanBound makespanLowerBound(const tamp::Problem &problem, const BoundOptions &options)
    {
        const Slack s = slackOf(problem, options);
        const std::vector<Part> &parts = problem.building.parts;
        const PartBoxes boxes = partBoxes(parts, s);
        MakespanBound b;
        b.positionTolerance = s.posTol;
        std::vector<RobotTerms> robots;
        for (const RobotSetup &setup : problem.robots)
        {
            robots.push_back(robotTerms(setup, boxes, s));
            const RobotTerms &t = robots.back();
            if (t.holds)
                b.toolSpeed = std::max(b.toolSpeed, t.toolSpeed);
            b.carriers += t.carries ? 1 : 0;
            b.holders += t.holds ? 1 : 0;
        }
        const Legs legs(parts, boxes, s);
        const double carrySum = partTerms(problem, robots, legs, boxes, s, b);
        workShareTerm(robots, legs, carrySum, b);
        if (b.oneCarrierPossible && b.carriers > 0)
            ChainSearch(problem, robots, legs, b, options.chainPathBudget).run(b);
        return b;
    }

    // ------------------------------------------------------------------ the previous bound

    namespace
    {
        /** The previous speed bound: every revolute joint's radius is the sum of all offsets and
            travels between it and the point (no axis geometry), and the base's prismatic speeds add. */
        double oldPointSpeedBound(const scene::RobotModel &model, const std::string &endEffector, double extra)
        {
            const scene::EndEffector &ee = model.endEffector(endEffector);
            std::vector<int> path = toolPath(model, ee);
            std::reverse(path.begin(), path.end());  // tool side first: the radius grows rootwards
            double radius = ee.X_link_tool.translation().norm() + extra;
            double speed = 0.0;
            for (const int j : path)
            {
                const scene::Joint &joint = model.joint(j);
                if (joint.isActive())
                    speed += joint.maxVelocity * (joint.type == scene::JointType::Prismatic ? 1.0 : radius);
                if (joint.type == scene::JointType::Prismatic)
                    radius += std::max(std::abs(joint.lower), std::abs(joint.upper));
                radius += joint.X_parent_joint.translation().norm();
            }
            return std::isfinite(speed) ? speed : kInf;
        }
    }  // namespace

    double speedOnlyBound(const tamp::Problem &problem, bool handovers)
    {
        ValidationOptions vopt;
        const double graspSlack = vopt.graspTolerance + problem.contactSkin;
        const std::size_t m = problem.robots.size();
        std::vector<Eigen::Vector3d> toolStart(m);
        std::vector<double> emptySpeed(m);
        std::vector<bool> carrier(m);
        for (std::size_t r = 0; r < m; ++r)
        {
            const RobotSetup &robot = problem.robots[r];
            carrier[r] = robot.can("pick") || robot.can("place") || robot.can("handover");
            scene::Kinematics fk(robot.model, robot.X_world_base);
            fk.update(robot.initialConfiguration());
            toolStart[r] = fk.toolPose(robot.model->endEffector(robot.endEffectorName())).translation();
            emptySpeed[r] = oldPointSpeedBound(*robot.model, robot.endEffectorName(), 0.0);
        }
        const std::vector<Part> &parts = problem.building.parts;
        const std::size_t n = parts.size();
        std::vector<double> halfDiagonal(n), carry(n), approach(n, kInf);
        for (std::size_t j = 0; j < n; ++j)
        {
            halfDiagonal[j] = boundingBox(parts[j].shape, Eigen::Isometry3d::Identity()).half.norm() + graspSlack;
            double v = 0.0;
            for (std::size_t r = 0; r < m; ++r)
                if (carrier[r])
                    v = std::max(v, oldPointSpeedBound(*problem.robots[r].model, problem.robots[r].endEffectorName(),
                                                       halfDiagonal[j]));
            const double d = (parts[j].X_world_goal.translation() - parts[j].X_world_start.translation()).norm();
            carry[j] = v > 0.0 ? d / v : 0.0;
            for (std::size_t r = 0; r < m; ++r)
                if (carrier[r] && problem.robots[r].can("pick"))
                {
                    const double gap =
                        std::max(0.0, (toolStart[r] - parts[j].X_world_start.translation()).norm() - halfDiagonal[j]);
                    approach[j] = std::min(approach[j], gap / emptySpeed[r]);
                }
            if (!std::isfinite(approach[j]))
                approach[j] = 0.0;
        }
        double vEmpty = 0.0;
        for (std::size_t r = 0; r < m; ++r)
            if (carrier[r])
                vEmpty = std::max(vEmpty, emptySpeed[r]);
        double single = 0.0, carrySum = 0.0, workSum = 0.0;
        for (std::size_t j = 0; j < n; ++j)
        {
            single = std::max(single, approach[j] + carry[j]);
            double in = approach[j];
            for (std::size_t i = 0; i < n; ++i)
                if (i != j && vEmpty > 0.0)
                {
                    const double gap =
                        (parts[i].X_world_goal.translation() - parts[j].X_world_start.translation()).norm() -
                        halfDiagonal[i] - halfDiagonal[j];
                    in = std::min(in, std::max(0.0, gap) / vEmpty);
                }
            carrySum += carry[j];
            workSum += carry[j] + in;
        }
        const double count = static_cast<double>(std::max<std::size_t>(1, m));
        return std::max(single, (handovers ? carrySum : workSum) / count);
    }
}  // namespace stamp::benchmarks
